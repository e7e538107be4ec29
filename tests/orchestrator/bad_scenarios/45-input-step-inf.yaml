# expect: {dir}/45-input-step-inf.yaml: inputs.plant.f_load.after: expected a finite number, got float inf
include: ../../../scenarios/base-closed-loop.yaml
inputs: {plant.f_load: {kind: step, at: 0.1, after: .inf}}
