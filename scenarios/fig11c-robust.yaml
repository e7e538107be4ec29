# Fig. 11 curve c: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm, 2DOFC + robust control
include: [fig11b-2dofc.yaml, parts/robust.yaml]
name: fig11c-robust
description: "Fig. 11 curve c: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm, 2DOFC + robust control"
