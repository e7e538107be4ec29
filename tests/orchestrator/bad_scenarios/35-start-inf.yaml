# expect: {dir}/35-start-inf.yaml: fmus.plant.start.M: expected a finite number, got float -inf
include: ../../../scenarios/base-closed-loop.yaml
fmus: {plant: {start: {M: -.inf}}}
