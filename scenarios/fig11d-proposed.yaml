# Fig. 11 curve d: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm, proposed scheme
include: [fig11b-2dofc.yaml, parts/proposed.yaml]
name: fig11d-proposed
description: "Fig. 11 curve d: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm, proposed scheme"
