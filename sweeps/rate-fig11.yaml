# Issue 13, section 1: at what rate were the paper's simulations made?  Fig. 11 (3M, 10 Hz sine of 0.1 cm), schemes b, c, d with the
# controller and observer sampled at 1, 2, 5, 10 and 20 kHz, and the plant's current loop either its
# 30 kHz PI loop or ideal (what a continuous-time simulation of the block diagram amounts to).
# 30 cases; the report runs it through lpmsm.paper.studies (reduced grid), `lpmsm sweep rate-fig11` in full.
name: rate-fig11
description: "rate convergence: Fig. 11 (3M, 10 Hz sine of 0.1 cm), schemes b, c, d x 1..20 kHz x current loop (30 kHz PI, ideal)"
base: fig11d-proposed
vary:
  - zip:                          # the schemes b, c, d (as parts/robust.yaml, parts/proposed.yaml)
      observer.w: [0.0, 0.5, 0.5]
      controller.w: [0.0, 0.5, 0.5]
      identifier.identify: [0, 0, 1]
      controller.adapt_ffc: [false, false, true]
  - zip:                          # the controller, observer and identifier rate: 1, 2, 5, 10, 20 kHz (parts/rate-*.yaml)
      controller.Ts: [0.001, 0.0005, 0.0002, 0.0001, 0.00005]
      observer.Ts: [0.001, 0.0005, 0.0002, 0.0001, 0.00005]
      identifier.Ts: [0.001, 0.0005, 0.0002, 0.0001, 0.00005]
      fmus/controller/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      fmus/observer/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      fmus/identifier/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      fmus/plant/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      record/interval: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
  - plant.ideal_current_loop: [false, true]   # the plant's 30 kHz PI current loop, or I_q = I_q* at once
metrics: [tracking_error_2norm, peak_current_command, dM_hat_final]
signals: false
timeout: 120 s
