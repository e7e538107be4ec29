# expect: {dir}/44-input-constant-nan.yaml: inputs.plant.f_load.value: expected a finite number, got float nan
include: ../../../scenarios/base-closed-loop.yaml
inputs: {plant.f_load: .nan}
