# Fig. 8 curve d: M = 3 x 4.55 kg, 1 N load step, proposed scheme
include: [fig8b-2dofc.yaml, parts/proposed.yaml]
name: fig8d-proposed
description: "Fig. 8 curve d: M = 3 x 4.55 kg, 1 N load step, proposed scheme"
