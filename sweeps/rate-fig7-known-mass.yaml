# Issue 13, section 3: eq. (34)'s 2.331 A assumes the full mass known at t = 0.  Fig. 7d with the mass
# change known in advance (dM_hat = 9.1 kg from t = 0, base fig7d-proposed-oracle) at 1, 2, 5, 10 and
# 20 kHz, the plant's current loop its 30 kHz PI loop or ideal; beside scheme d of rate-fig7 (the online
# identifier) in the report's rate table.  10 cases.
name: rate-fig7-known-mass
description: "rate convergence: Fig. 7d with dM known from t = 0 x 1..20 kHz x current loop (30 kHz PI, ideal)"
base: fig7d-proposed-oracle
vary:
  - zip:                          # the controller, observer and identifier rate: 1, 2, 5, 10, 20 kHz
      controller.Ts: [0.001, 0.0005, 0.0002, 0.0001, 0.00005]
      observer.Ts: [0.001, 0.0005, 0.0002, 0.0001, 0.00005]
      identifier.Ts: [0.001, 0.0005, 0.0002, 0.0001, 0.00005]
      fmus/controller/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      fmus/observer/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      fmus/identifier/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      fmus/plant/step: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
      record/interval: [1/1000, 1/2000, 1/5000, 1/10000, 1/20000]
  - plant.ideal_current_loop: [false, true]   # the plant's 30 kHz PI current loop, or I_q = I_q* at once
metrics: [tracking_error_2norm, peak_current_command, rise_time_90, overshoot]
signals: false
timeout: 120 s
