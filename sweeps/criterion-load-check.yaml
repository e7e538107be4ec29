# The evidence for the studies' instability criterion under a load (docs/studies.md, "Why the
# velocity"): schemes (c) and (d) after a 0.1 cm step at t = 0 and a load step (0 or 5 N) at
# 0.1 s, run for 3 s, with the envelope ratios of the velocity, the current command and the
# tracking error over [0.1, 0.5] s beside the reference, the velocity's over [1, 3] s.
# 2 x 2 x 4 x 3 x 2 = 96 cases of 3 s.
name: criterion-load-check
description: "Evidence for the instability criterion under a load: schemes c and d, 0 and 5 N, 3 s"
base: fig7d-proposed
set:
  stop_time: 3.0
  inputs/plant.f_load: {kind: step, at: 0.1, before: 0.0, after: 0.0}
  record/variables: [controller.e_x, plant.x, plant.v, observer.iq_ref, identifier.dM_hat]
  metrics/v_0p1_0p5: {kind: envelope_ratio, signal: plant.v, start: 0.1, stop: 0.5}
  metrics/v_1_3: {kind: envelope_ratio, signal: plant.v, start: 1.0, stop: 3.0}
  metrics/iq_0p1_0p5: {kind: envelope_ratio, signal: observer.iq_ref, start: 0.1, stop: 0.5}
  metrics/ex_0p1_0p5: {kind: envelope_ratio, signal: controller.e_x, start: 0.1, stop: 0.5}
vary:
  - zip:
      identifier.identify: [0, 1]
      controller.adapt_ffc: [false, true]
  - plant.M: [4.55, 13.65]
  - connections/plant.iq_ref/delay: [0 ms, 1 ms, 2 ms, 3 ms]
  - zip:
      observer.w: [0.3, 0.5, 0.7]
      controller.w: [0.3, 0.5, 0.7]
  - inputs/plant.f_load/after: [0.0, 5.0]
metrics: [v_0p1_0p5, v_1_3, iq_0p1_0p5, ex_0p1_0p5]
unstable: [{metric: v_1_3, above: 0.9}]
signals: false
timeout: 120 s
