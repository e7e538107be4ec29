# expect: {dir}/50-csv-not-utf8.yaml: inputs.controller.x_cmd: {dir}/data/latin1.csv: not UTF-8 text: byte 0xe9 at offset 16 (line 3) cannot be decoded; save the file as UTF-8
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: csv, file: data/latin1.csv, column: x}}
