# Scheme (d), the proposed one: robust control plus the feedforward adapted online with
# M_eq = M + (1 - w) dM_hat (eq. 36-37) from the mass identifier of eq. (41).
include: robust.yaml
fmus:
  observer:
    start: {identify: 1}
  controller:
    start: {adapt_ffc: true}
