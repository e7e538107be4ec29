# Fig. 3a of the paper: nominal mass, 0.1 cm position step, 2DOF controller only.
# Published: 90 % response time 0.05 s (the reference model's t_rc), no overshoot.
include: base-closed-loop.yaml
name: fig3a-nominal-step
description: nominal mass, 0.1 cm step command at t = 0, 2DOF controller only, no dead time
inputs:
  controller.x_cmd: {kind: step, at: 0, before: 0.0, after: 1.0e-3}
metrics:
  rise_time_90: {signal: plant.x, target: 1.0e-3, unit: m}
  overshoot: {signal: plant.x, target: 1.0e-3, unit: m}
  final_position: {kind: final, signal: plant.x, unit: m}
  peak_current_command: {kind: peak, signal: controller.iq_c, unit: A}
  tracking_error_2norm: {signal: controller.e_x, unit: m}
