# The measured load-force step of 5.316 N (Figs. 4b, 10), at t = 0.02 s, command held at 0.
include: load-1N.yaml
inputs:
  plant.f_load: {kind: step, at: 0.02, before: 0.0, after: 5.316}
