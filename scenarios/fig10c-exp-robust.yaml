# Fig. 10 curve c conditions: dM = 11.08 kg, 5.316 N load step, 2 ms dead time, quantization, 2DOFC + robust control
include: [fig10b-exp-2dofc.yaml, parts/robust.yaml]
name: fig10c-exp-robust
description: "Fig. 10 curve c conditions: dM = 11.08 kg, 5.316 N load step, 2 ms dead time, quantization, 2DOFC + robust control"
