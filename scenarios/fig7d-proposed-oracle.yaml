# Diagnostic beside Fig. 7d: the proposed scheme with the mass change known from t = 0
# (the controller's dM_hat input held at the true 9.1 kg instead of the identifier's estimate).
# It separates what the sampled identifier's start-up costs from what the scheme itself leaves.
include: fig7d-proposed.yaml
name: fig7d-proposed-oracle
description: as fig7d-proposed, with dM_hat = 9.1 kg given to the feedforward from t = 0
connections:
  controller.dM_hat: null
inputs:
  controller.dM_hat: 9.1
