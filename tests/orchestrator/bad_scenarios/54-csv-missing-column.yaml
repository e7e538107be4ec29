# expect: {dir}/54-csv-missing-column.yaml: inputs.controller.x_cmd: {dir}/data/nan.csv: no column 'y' (columns: time, x)
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: csv, file: data/nan.csv, column: y}}
