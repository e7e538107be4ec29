# Fig. 12 curve d conditions: dM = 11.08 kg, 10 Hz sine, 2 ms dead time, quantization, proposed scheme
include: [fig12b-exp-2dofc.yaml, parts/proposed.yaml]
name: fig12d-exp-proposed
description: "Fig. 12 curve d conditions: dM = 11.08 kg, 10 Hz sine, 2 ms dead time, quantization, proposed scheme"
fmus:
  identifier:
    start: {gsc_delay: 2}      # the experiment's known dead time in G_sc, as the observer's (parts/experiment.yaml)
