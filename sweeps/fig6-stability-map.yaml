# The paper's Fig. 6 by co-simulation: the stability limit of the weighting factor w over the true
# mass (M/M_nominal 1..3) and the drive's dead time (0..4 ms) on the current-command connection
# plant.iq_ref <- observer.iq_ref, for both readings of where G_sc acts (observer.gsc_placement
# 1 = identifier only, the headline; 0 = command branch).  Scheme (c), 2DOFC + robust control,
# from a 0.1 cm step at t = 0; the identifier and the adapted feedforward are off (they are not
# part of the loop the analytic limits describe).
#
# Instability: envelope_ratio > 0.9, where envelope_ratio is max|v| of the plant's velocity over
# [0.3, 0.5] s divided by max|v| over [0.1, 0.3) s (docs/studies.md: why this signal, window and
# threshold).
# The limit of w per (reading, M, dead time) is the largest w below the first unstable one
# (lpmsm.paper.study_fig6.stability_limits).
#
# 2 x 5 x 5 x 41 = 2050 cases of 0.5 s simulated.  w stops at 1: the observer FMU refuses w > 1
# (its parameter range [0, 1]), so a limit above 1 shows as "> 1".
name: fig6-stability-map
description: "Fig. 6 by simulation: stability limit of w over M/M_nominal 1..3 and dead time 0..4 ms, both G_sc readings"
base: fig7c-robust
set:
  stop_time: 0.5
  record/variables: [controller.e_x, plant.x, plant.v, observer.iq_ref, observer.dM_hat]
  metrics/envelope_ratio: {signal: plant.v, start: 0.1}
vary:
  - observer.gsc_placement: [1, 0]
  - plant.M: [4.55, 6.825, 9.1, 11.375, 13.65]
  - connections/plant.iq_ref/delay: [0 ms, 1 ms, 2 ms, 3 ms, 4 ms]
  - observer.w: {linspace: [0.0, 1.0, 41]}
metrics: [envelope_ratio, tracking_error_2norm, peak_current_command]
unstable: [{metric: envelope_ratio, above: 0.9}]
signals: false
timeout: 60 s
