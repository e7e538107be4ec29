# A 10 Hz sinusoidal position command of 0.1 cm amplitude from t = 0 (Figs. 11, 12).
stop_time: 0.5
inputs:
  controller.x_cmd: {kind: sine, amplitude: 1.0e-3, frequency: 10 Hz}
metrics:
  tracking_error_2norm: {signal: controller.e_x, unit: m}
  peak_current_command: {kind: peak, signal: observer.iq_ref, unit: A}
