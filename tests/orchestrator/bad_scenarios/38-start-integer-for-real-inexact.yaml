# expect: {dir}/38-start-integer-for-real-inexact.yaml: fmus.plant.start.M: plant.M is Real: the integer 9.00719e+15 has no exact 64-bit float value
include: ../../../scenarios/base-closed-loop.yaml
fmus: {plant: {start: {M: 9007199254740993}}}
