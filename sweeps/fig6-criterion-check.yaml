# The evidence for the studies' instability criterion (docs/studies.md, "The instability
# criterion"): the Fig. 6 loop of fig6-stability-map run for 3 s on a coarser grid, with the
# criterion's envelope ratio over the windows compared there.  The reference is the velocity's
# envelope over [1, 3] s; the criterion is the one over [0.1, 0.5] s (what the studies compute
# from their 0.5 s runs: a run is causal, so its first 0.5 s are those of the 0.5 s run).
# 2 x 3 x 5 x 21 = 630 cases of 3 s.
name: fig6-criterion-check
description: "Evidence for the instability criterion: the Fig. 6 loop for 3 s, envelope ratios over several windows"
base: fig7c-robust
set:
  stop_time: 3.0
  record/variables: [controller.e_x, plant.x, plant.v, observer.iq_ref, observer.dM_hat]
  metrics/v_0p1_0p3: {kind: envelope_ratio, signal: plant.v, start: 0.1, stop: 0.3}
  metrics/v_0p1_0p5: {kind: envelope_ratio, signal: plant.v, start: 0.1, stop: 0.5}
  metrics/v_0p1_1: {kind: envelope_ratio, signal: plant.v, start: 0.1, stop: 1.0}
  metrics/v_1_3: {kind: envelope_ratio, signal: plant.v, start: 1.0, stop: 3.0}
  metrics/iq_0p1_0p5: {kind: envelope_ratio, signal: observer.iq_ref, start: 0.1, stop: 0.5}
  metrics/iq_1_3: {kind: envelope_ratio, signal: observer.iq_ref, start: 1.0, stop: 3.0}
  metrics/ex_0p1_0p5: {kind: envelope_ratio, signal: controller.e_x, start: 0.1, stop: 0.5}
vary:
  - observer.gsc_placement: [1, 0]
  - plant.M: [4.55, 9.1, 13.65]
  - connections/plant.iq_ref/delay: [0 ms, 1 ms, 2 ms, 3 ms, 4 ms]
  - observer.w: {linspace: [0.0, 1.0, 21]}
metrics: [v_0p1_0p3, v_0p1_0p5, v_0p1_1, v_1_3, iq_0p1_0p5, iq_1_3, ex_0p1_0p5]
unstable: [{metric: v_1_3, above: 0.9}]
signals: false
timeout: 120 s
