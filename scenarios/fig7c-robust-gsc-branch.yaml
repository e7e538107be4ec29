# The other reading of the missing Fig. 2: G_sc on the observer's command branch, so the
# compensation sees it too (gsc_placement 0).
include: fig7c-robust.yaml
name: fig7c-robust-gsc-branch
description: as fig7c-robust, with G_sc on the observer's command branch (gsc_placement 0)
fmus:
  observer:
    start: {gsc_placement: 0}
