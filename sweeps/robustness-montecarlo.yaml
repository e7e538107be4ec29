# Robustness of the three schemes to plant uncertainty, Monte Carlo.  Each case: a 0.1 cm step
# at t = 0 and a load-force step at t = 0.1 s (after the step response), 0.5 s simulated, with the
# plant's true mass, damping, force constant, load and dead time drawn below.  The controller and
# the observer keep the nominal M = 4.55 kg, D = 56.875 kg/s, Kt = 35.44 N/A: only the plant's
# values vary (plant.Kt is the true force constant, controller.Kt and observer.Kt the assumed one).
#
# The scheme is the first factor, zipped start values on the base fig7d-proposed (the same
# metrics, bit for bit, as fig7b-2dofc, fig7c-robust and fig7d-proposed at their own values):
#   2DOFC           observer.w 0,   identify 0, controller.adapt_ffc false
#   2DOFC + robust  observer.w 0.5, identify 0, controller.adapt_ffc false
#   proposed        observer.w 0.5, identify 1, controller.adapt_ffc true
# 500 Latin-hypercube draws of M in [M, 3M], D in [0.5 D, 1.5 D], Kt in [0.9 Kt, 1.1 Kt], the load
# in [0, 5] N and the dead time in [0, 3] ms, the dead time rounded to the millisecond (a connection
# delay is a whole number of the 1 ms communication step; so 1 and 2 ms are each about a third of
# the draws, 0 and 3 ms a sixth), the same 500 plants for the three schemes: 1500 cases.
# Instability as in fig6-stability-map (envelope_ratio of the velocity above 0.9).
name: robustness-montecarlo
description: "Monte Carlo of the three schemes over M, D, Kt, load step and dead time (500 cases per scheme)"
base: fig7d-proposed
set:
  stop_time: 0.5
  inputs/plant.f_load: {kind: step, at: 0.1, before: 0.0, after: 0.0}
  record/variables: [controller.e_x, plant.x, plant.v, observer.iq_ref, identifier.dM_hat]
  metrics/envelope_ratio: {signal: plant.v, start: 0.1}
vary:
  - zip:
      observer.w: [0.0, 0.5, 0.5]
      identifier.identify: [0, 0, 1]
      controller.adapt_ffc: [false, false, true]
  - sample:
      n: 500
      seed: 2006
      method: latin-hypercube
      plant.M: {uniform: [4.55, 13.65]}
      plant.D: {uniform: [28.4375, 85.3125]}
      plant.Kt: {uniform: [31.896, 38.984]}
      inputs/plant.f_load/after: {uniform: [0.0, 5.0]}
      connections/plant.iq_ref/delay: {uniform: [0 ms, 3 ms], step: 1 ms}
metrics: [tracking_error_2norm, peak_current_command, dM_hat_final, envelope_ratio]
unstable: [{metric: envelope_ratio, above: 0.9}]
signals: false
timeout: 60 s
