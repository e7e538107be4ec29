# expect: {dir}/14-fmus-as-list.yaml: fmus: expected a mapping of FMU instance names to FMU specs, got list ['plant', 'controller']
stop_time: 0.3
fmus:
  - plant
  - controller
connections:
  controller.x: plant.x
record: {variables: [plant.x]}
