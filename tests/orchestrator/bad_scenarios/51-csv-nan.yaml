# expect: {dir}/51-csv-nan.yaml: inputs.controller.x_cmd: {dir}/data/nan.csv: line 3: expected finite numbers in columns 'time' and 'x', got '0.1' and 'nan'
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: csv, file: data/nan.csv, column: x}}
