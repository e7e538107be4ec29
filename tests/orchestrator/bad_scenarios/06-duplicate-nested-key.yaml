# expect: {dir}/06-duplicate-nested-key.yaml: fmus.plant.step: duplicate key, set at line 5 and again at line 6; give each key once
include: ../../../scenarios/base-closed-loop.yaml
fmus:
  plant:
    step: 1/30000
    step: 1/60000
