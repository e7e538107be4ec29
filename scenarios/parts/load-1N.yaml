# A 1 N load-force step at t = 0.02 s with the position command held at 0 (Figs. 3b, 8).
stop_time: 0.5
inputs:
  plant.f_load: {kind: step, at: 0.02, before: 0.0, after: 1.0}
metrics:
  max_dip: {signal: plant.x, start: 0.02, unit: m}
  dip_time: {signal: plant.x, start: 0.02, unit: m}
  restore_time: {signal: plant.x, start: 0.02, unit: m}
  peak_velocity: {kind: peak, signal: plant.v, start: 0.02, unit: m/s}
  peak_current_command: {kind: peak, signal: observer.iq_ref, start: 0.02, unit: A}
  final_position: {kind: final, signal: plant.x, unit: m}
  final_current_command: {kind: final, signal: observer.iq_ref, unit: A}
