# A 0.1 cm position step command at t = 0 (Figs. 3a, 7, 9).
stop_time: 0.5
inputs:
  controller.x_cmd: {kind: step, at: 0, before: 0.0, after: 1.0e-3}
metrics:
  rise_time_90: {signal: plant.x, target: 1.0e-3, unit: m}
  overshoot: {signal: plant.x, target: 1.0e-3, unit: m}
  final_position: {kind: final, signal: plant.x, unit: m}
  tracking_error_2norm: {signal: controller.e_x, unit: m}
  peak_current_command: {kind: peak, signal: observer.iq_ref, unit: A}
