# Fig. 3b: nominal mass, 1 N load-force step, 2DOF controller with the published PI gains
include: [base-closed-loop.yaml, parts/load-1N.yaml]
name: fig3b-load-step
description: "Fig. 3b: nominal mass, 1 N load-force step, 2DOF controller with the published PI gains"
