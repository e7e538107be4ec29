# Fig. 10 curve b conditions: dM = 11.08 kg, 5.316 N load step, 2 ms dead time, quantization, 2DOFC only
include: [base-closed-loop.yaml, parts/experiment.yaml, parts/mass-experiment.yaml, parts/load-5.316N.yaml]
name: fig10b-exp-2dofc
description: "Fig. 10 curve b conditions: dM = 11.08 kg, 5.316 N load step, 2 ms dead time, quantization, 2DOFC only"
