# Fig. 12 curve c conditions: dM = 11.08 kg, 10 Hz sine, 2 ms dead time, quantization, 2DOFC + robust control
include: [fig12b-exp-2dofc.yaml, parts/robust.yaml]
name: fig12c-exp-robust
description: "Fig. 12 curve c conditions: dM = 11.08 kg, 10 Hz sine, 2 ms dead time, quantization, 2DOFC + robust control"
