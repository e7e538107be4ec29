# Fig. 3a with the real drive's ~2 ms dead time (paper Fig. 4a) injected by the
# orchestrator on the current command observer.iq_ref -> plant.iq_ref: the plant
# receives at t the command the observer issued at t - 2 ms (60 plant ticks).
include: fig3a-nominal-step.yaml
name: fig3a-deadtime-2ms
description: as fig3a-nominal-step, with a 2 ms dead time on the current command
connections:
  plant.iq_ref: {from: observer.iq_ref, delay: 2 ms}
