# Fig. 7 curve b: M = 3 x 4.55 kg, 0.1 cm step, 2DOF controller only
include: [base-closed-loop.yaml, parts/mass-3x.yaml, parts/step-0.1cm.yaml]
name: fig7b-2dofc
description: "Fig. 7 curve b: M = 3 x 4.55 kg, 0.1 cm step, 2DOF controller only"
