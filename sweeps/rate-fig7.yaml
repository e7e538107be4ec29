# Issue 13, section 1: at what rate were the paper's simulations made?  Fig. 7 (3M, 0.1 cm step), schemes b, c, d and d with G_sc = 1 with the
# controller and observer sampled at 1, 2, 5, 10 and 20 kHz, and the plant's current loop either its
# 30 kHz PI loop or ideal (what a continuous-time simulation of the block diagram amounts to).
# 40 cases; the report runs it through lpmsm.paper.studies (reduced grid), `lpmsm sweep rate-fig7` in full.
name: rate-fig7
description: "rate convergence: Fig. 7 (3M, 0.1 cm step), schemes b, c, d and d with G_sc = 1 x 1..20 kHz x current loop (30 kHz PI, ideal)"
base: fig7d-proposed
vary:
  - zip:                          # the schemes b, c, d and d with G_sc = 1 (fig7b, fig7c, fig7d, fig7d_gsc1)
      observer.w: [0.0, 0.5, 0.5, 0.5]
      controller.w: [0.0, 0.5, 0.5, 0.5]
      identifier.identify: [0, 0, 1, 1]
      controller.adapt_ffc: [false, false, true, true]
      observer.use_gsc: [true, true, true, false]
      identifier.use_gsc: [true, true, true, false]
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
metrics: [tracking_error_2norm, peak_current_command, dM_hat_0.1s, rise_time_90, overshoot]
signals: false
timeout: 120 s
