# Fig. 7 text: the proposed scheme with G_sc = 1 (the paper: a slight error in the identified dM
# and a 2-norm of 0.0028 instead of 0.0016).
include: fig7d-proposed.yaml
name: fig7d-proposed-gsc1
description: as fig7d-proposed, with G_sc = 1 (use_gsc off)
fmus:
  observer:
    start: {use_gsc: false}
  identifier:
    start: {use_gsc: false}
