# Fig. 4a conditions: nominal mass, 0.1 cm step, 2 ms dead time, encoder quantization, 2DOFC
include: [base-closed-loop.yaml, parts/experiment.yaml, parts/step-0.1cm.yaml]
name: fig4a-exp-step
description: "Fig. 4a conditions: nominal mass, 0.1 cm step, 2 ms dead time, encoder quantization, 2DOFC"
