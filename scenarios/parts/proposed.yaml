# Scheme (d), the proposed one: robust control plus the feedforward adapted online with
# M_eq = M + (1 - w) dM_hat (eq. 36-37) from the mass identifier of eq. (41).
#
# The identifier runs as its own FMU at the start of each sample (issue 13, section 2): its integrated
# equation needs the sample's measurements and only the commands before it, so the estimate from the
# first motion adapts the feedforward of the same sample.  The observer's own identifier is off (it
# would give the same estimate one sample later, after the controller has used the previous one).
#
#   identifier -> controller -> observer -> plant     (Gauss-Seidel, explicit order)
#   identifier reads plant.x, plant.v of this sample and observer.iq_ref of the previous one.
include: robust.yaml
master:
  order: [identifier, controller, observer, plant]
fmus:
  identifier:
    fmu: identifier
    step: 1 ms
    start: {identify: 1}
  controller:
    start: {adapt_ffc: true}
connections:
  identifier.iq_ref: observer.iq_ref
  identifier.x: plant.x
  identifier.v: plant.v
  controller.dM_hat: identifier.dM_hat
  controller.dD_hat: identifier.dD_hat
record:
  variables:
    - controller.x_cmd
    - plant.x
    - plant.v
    - plant.iq
    - controller.x_ref
    - controller.e_x
    - controller.iq_c
    - observer.iq_ref
    - plant.iq_ref
    - observer.iq_comp
    - observer.eps_d
    - identifier.dM_hat
    - identifier.dD_hat
metrics:
  dM_hat_0.1s: {kind: final, signal: identifier.dM_hat, stop: 0.1, unit: kg}
  dM_hat_final: {kind: final, signal: identifier.dM_hat, unit: kg}
