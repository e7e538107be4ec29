# The experiments of Figs. 9, 10, 12: dM = 11.08 kg added to the 4.55 kg stage (M = 15.63 kg).
fmus:
  plant:
    start: {M: 15.63}
