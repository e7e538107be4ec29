# Fig. 9 curve c conditions: dM = 11.08 kg, 0.1 cm step, 2 ms dead time, quantization, 2DOFC + robust control
include: [fig9b-exp-2dofc.yaml, parts/robust.yaml]
name: fig9c-exp-robust
description: "Fig. 9 curve c conditions: dM = 11.08 kg, 0.1 cm step, 2 ms dead time, quantization, 2DOFC + robust control"
