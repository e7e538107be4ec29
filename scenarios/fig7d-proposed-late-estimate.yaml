# Diagnostic beside Fig. 7d: the data flow before issue 13, section 2, in three FMUs.  The observer's
# own identifier feeds the feedforward; the controller steps before the observer, so the estimate from
# the sample at t_k reaches the feedforward at t_k+1 (the first motion's estimate at the third sample).
# The observer computes the same estimates as the identifier FMU (tests/fmus/test_identifier_model.py),
# so the difference from fig7d-proposed is the data flow alone.  `lpmsm bench` times this loop (the
# three-FMU Fig. 7d of every earlier measurement).
include: fig7d-proposed.yaml
name: fig7d-proposed-late-estimate
description: as fig7d-proposed, with the observer's identifier feeding the feedforward one sample later
master:
  order: [controller, observer, plant]
fmus:
  identifier: null
  observer: {start: {identify: 1}}
connections:
  identifier.iq_ref: null
  identifier.x: null
  identifier.v: null
  controller.dM_hat: observer.dM_hat
  controller.dD_hat: observer.dD_hat
record:
  variables: [controller.x_cmd, plant.x, plant.v, plant.iq, controller.x_ref, controller.e_x, controller.iq_c,
              observer.iq_ref, plant.iq_ref, observer.iq_comp, observer.eps_d, observer.dM_hat, observer.dD_hat]
metrics:
  dM_hat_0.1s: {signal: observer.dM_hat}
  dM_hat_final: {signal: observer.dM_hat}
