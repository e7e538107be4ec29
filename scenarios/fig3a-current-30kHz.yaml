# Fig. 3a, the first 50 ms, with the plant stepped and recorded at its current-loop rate:
# the q-axis current inside each 1 ms sample (the 30 kHz PI loop and its ripple), which the
# 1 ms cases, recording at the communication points only, do not show.
include: fig3a-nominal-step.yaml
name: fig3a-current-30kHz
description: "Fig. 3a step, first 50 ms, plant stepped and recorded at 30 kHz: the current inside the sample"
stop_time: 0.05
fmus:
  plant:
    step: 1/30000
record:
  interval: 1/30000
metrics:
  rise_time_90: null
  overshoot: null
  final_position: null
  tracking_error_2norm: null
  peak_current: {kind: peak, signal: plant.iq, unit: A}
