# expect: {dir}/53-csv-nul-byte.yaml: inputs.controller.x_cmd: {dir}/data/nul.csv: line 3: expected numbers in columns 'time' and 'x'
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: csv, file: data/nul.csv, column: x}}
