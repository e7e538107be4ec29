# Simulated cases of Section IV-C: the true moving mass is 3 x 4.55 kg (dM = 9.1 kg);
# controller and observer keep the nominal 4.55 kg.
fmus:
  plant:
    start: {M: 13.65}
