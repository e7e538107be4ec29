# The other reading of the missing Fig. 2 for the proposed scheme (gsc_placement 0).
include: fig7d-proposed.yaml
name: fig7d-proposed-gsc-branch
description: as fig7d-proposed, with G_sc on the observer's command branch (gsc_placement 0)
fmus:
  observer:
    start: {gsc_placement: 0}
