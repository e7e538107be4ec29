# expect: {dir}/46-input-sine-frequency-nan.yaml: inputs.controller.x_cmd.frequency: expected a finite number, got float nan
include: ../../../scenarios/base-closed-loop.yaml
inputs: {controller.x_cmd: {kind: sine, amplitude: 1e-3, frequency: .nan}}
