# expect: {dir}/10-truncated-flow-mapping.yaml: invalid YAML at line 4, column 33: expected ',' or '}', but got '<stream end>'
stop_time: 0.3
fmus:
  plant: {fmu: plant, step: 1/30