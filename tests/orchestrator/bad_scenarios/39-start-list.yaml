# expect: {dir}/39-start-list.yaml: fmus.plant.start.M: expected a number, boolean or string, got list [1, 2]
include: ../../../scenarios/base-closed-loop.yaml
fmus: {plant: {start: {M: [1, 2]}}}
