# Fig. 8 curve b: M = 3 x 4.55 kg, 1 N load step, 2DOF controller only
include: [base-closed-loop.yaml, parts/mass-3x.yaml, parts/load-1N.yaml]
name: fig8b-2dofc
description: "Fig. 8 curve b: M = 3 x 4.55 kg, 1 N load step, 2DOF controller only"
