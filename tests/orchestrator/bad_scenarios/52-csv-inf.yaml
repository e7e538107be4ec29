# expect: {dir}/52-csv-inf.yaml: inputs.controller.x_cmd: {dir}/data/inf.csv: line 3: expected finite numbers in columns 'time' and 'x', got '0.1' and '1e400'
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: csv, file: data/inf.csv, column: x}}
