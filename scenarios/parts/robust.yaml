# Scheme (c): 2DOFC + robust control, w(s) = 0.5/(1 + 0.001 s).  G_sc acts on the identifier's
# signal only (gsc_placement 1): the reading that reproduces the paper's 2-norms together with
# eq. (38) (docs/reproduction.md).  The controller's w is used only by the adapted feedforward.
fmus:
  observer:
    start: {w: 0.5, gsc_placement: 1}
  controller:
    start: {w: 0.5}
