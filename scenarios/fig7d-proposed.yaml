# Fig. 7 curve d: M = 3 x 4.55 kg, 0.1 cm step, proposed scheme (adapted FFC + robust control)
include: [fig7b-2dofc.yaml, parts/proposed.yaml]
name: fig7d-proposed
description: "Fig. 7 curve d: M = 3 x 4.55 kg, 0.1 cm step, proposed scheme (adapted FFC + robust control)"
