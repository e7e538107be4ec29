# expect: {dir}/64-fmu-name-not-identifier.yaml: fmus.my-plant: an FMU instance name must be an identifier (letters, digits, _)
stop_time: 0.3
fmus:
  my-plant: {fmu: plant, step: 1/30000}
record: {variables: [my-plant.x]}
