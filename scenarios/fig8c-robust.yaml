# Fig. 8 curve c: M = 3 x 4.55 kg, 1 N load step, 2DOFC + robust control
include: [fig8b-2dofc.yaml, parts/robust.yaml]
name: fig8c-robust
description: "Fig. 8 curve c: M = 3 x 4.55 kg, 1 N load step, 2DOFC + robust control"
