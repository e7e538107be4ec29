# expect: {dir}/49-input-table-times-decrease.yaml: inputs.controller.x_cmd.points: the times must increase strictly
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: table, points: [[0, 0], [0.2, 1], [0.1, 2]]}}
