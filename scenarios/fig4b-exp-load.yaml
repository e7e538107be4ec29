# Fig. 4b conditions: nominal mass, 5.316 N load step, 2 ms dead time, encoder quantization, 2DOFC
include: [base-closed-loop.yaml, parts/experiment.yaml, parts/load-5.316N.yaml]
name: fig4b-exp-load
description: "Fig. 4b conditions: nominal mass, 5.316 N load step, 2 ms dead time, encoder quantization, 2DOFC"
