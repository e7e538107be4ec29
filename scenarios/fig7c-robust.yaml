# Fig. 7 curve c: M = 3 x 4.55 kg, 0.1 cm step, 2DOFC + robust control w(s) = 0.5/(1 + 0.001 s)
include: [fig7b-2dofc.yaml, parts/robust.yaml]
name: fig7c-robust
description: "Fig. 7 curve c: M = 3 x 4.55 kg, 0.1 cm step, 2DOFC + robust control w(s) = 0.5/(1 + 0.001 s)"
