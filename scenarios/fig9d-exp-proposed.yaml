# Fig. 9 curve d conditions: dM = 11.08 kg, 0.1 cm step, 2 ms dead time, quantization, proposed scheme
include: [fig9b-exp-2dofc.yaml, parts/proposed.yaml]
name: fig9d-exp-proposed
description: "Fig. 9 curve d conditions: dM = 11.08 kg, 0.1 cm step, 2 ms dead time, quantization, proposed scheme"
fmus:
  identifier:
    start: {gsc_delay: 2}      # the experiment's known dead time in G_sc, as the observer's (parts/experiment.yaml)
