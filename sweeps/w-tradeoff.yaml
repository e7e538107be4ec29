# The trade-off of the weighting factor w: tracking-error 2-norm against the peak current command
# and its peak rate for w = 0..0.9, at the nominal and the triple mass, without dead time and with
# the drive's 2 ms, for scheme (c) 2DOFC + robust control and (d) the proposed scheme (observer.w
# and controller.w zipped: the adapted feedforward uses M_eq = M + (1 - w) dM).  A 0.1 cm step at
# t = 0, 0.5 s, no load.  2 x 2 x 2 x 19 = 152 cases.
# The rate is the largest change of the command in one 1 ms sample, in A/s: over the whole run
# (peak_current_rate; mostly the first sample's jump from 0 to the feedforward's answer to the
# step) and from 1 ms on (peak_current_rate_after_1ms; without that jump).
# Instability as in fig6-stability-map (envelope_ratio of the velocity above 0.9).
name: w-tradeoff
description: "w trade-off: 2-norm vs peak current and current rate, w = 0..0.9, M and 3M, 0 and 2 ms dead time"
base: fig7d-proposed
set:
  stop_time: 0.5
  record/variables: [controller.e_x, plant.x, plant.v, observer.iq_ref, identifier.dM_hat]
  metrics/envelope_ratio: {signal: plant.v, start: 0.1}
  metrics/peak_current_rate: {kind: peak_rate, signal: observer.iq_ref, unit: A}
  metrics/peak_current_rate_after_1ms: {kind: peak_rate, signal: observer.iq_ref, start: 0.001, unit: A}
vary:
  - zip:
      identifier.identify: [0, 1]
      controller.adapt_ffc: [false, true]
  - plant.M: [4.55, 13.65]
  - connections/plant.iq_ref/delay: [0 ms, 2 ms]
  - zip:
      observer.w: {linspace: [0.0, 0.9, 19]}
      controller.w: {linspace: [0.0, 0.9, 19]}
metrics: [tracking_error_2norm, peak_current_command, peak_current_rate, peak_current_rate_after_1ms, envelope_ratio]
unstable: [{metric: envelope_ratio, above: 0.9}]
signals: false
timeout: 60 s
