# Fig. 9 curve b conditions: dM = 11.08 kg added, 0.1 cm step, 2 ms dead time, quantization, 2DOFC only
include: [base-closed-loop.yaml, parts/experiment.yaml, parts/mass-experiment.yaml, parts/step-0.1cm.yaml]
name: fig9b-exp-2dofc
description: "Fig. 9 curve b conditions: dM = 11.08 kg added, 0.1 cm step, 2 ms dead time, quantization, 2DOFC only"
