# expect: {dir}/48-input-table-nan.yaml: inputs.controller.x_cmd.points: expected finite numbers, got [0.1, nan] (point 2)
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: table, points: [[0, 0], [0.1, .nan]]}}
