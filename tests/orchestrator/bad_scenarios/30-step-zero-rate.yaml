# expect: {dir}/30-step-zero-rate.yaml: fmus.plant.step: a rate must be positive, got '0 Hz'
include: ../../../scenarios/base-closed-loop.yaml
fmus: {plant: {step: 0 Hz}}
