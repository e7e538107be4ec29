# expect: {dir}/47-input-ramp-slope-string-inf.yaml: inputs.controller.x_cmd.slope: expected a finite number, got str '-inf'
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: ramp, slope: '-inf'}}
