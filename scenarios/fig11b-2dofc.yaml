# Fig. 11 curve b: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm, 2DOF controller only
include: [base-closed-loop.yaml, parts/mass-3x.yaml, parts/sine-10Hz.yaml]
name: fig11b-2dofc
description: "Fig. 11 curve b: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm, 2DOF controller only"
