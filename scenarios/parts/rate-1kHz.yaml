# Controller and observer sampled at 1 kHz (Ts = 1000 us, one sample per communication step),
# recorded at that rate so the metrics see every sample (issue 13, section 1: at what rate were the
# paper's simulations made?).  The plant keeps its own 30 kHz PI current loop and takes the same step
# (it accepts any step length); add parts/ideal-current-loop.yaml for the continuous-time reading of
# the block diagram.  The 2 ms dead time of the experimental parts is a master delay (whole ticks) and
# gsc_delay counts samples, so these parts are for the simulated cases (Figs. 3, 7, 8, 11) only.
fmus:
  controller:
    step: 1/1000
    start: {Ts: 0.001}
  observer:
    step: 1/1000
    start: {Ts: 0.001}
  plant:
    step: 1/1000
record:
  interval: 1/1000
