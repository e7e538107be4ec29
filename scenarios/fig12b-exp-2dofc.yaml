# Fig. 12 curve b conditions: dM = 11.08 kg, 10 Hz sine of 0.1 cm, 2 ms dead time, quantization, 2DOFC only
include: [base-closed-loop.yaml, parts/experiment.yaml, parts/mass-experiment.yaml, parts/sine-10Hz.yaml]
name: fig12b-exp-2dofc
description: "Fig. 12 curve b conditions: dM = 11.08 kg, 10 Hz sine of 0.1 cm, 2 ms dead time, quantization, 2DOFC only"
