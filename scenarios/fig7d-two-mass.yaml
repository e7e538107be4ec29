# Fig. 7d (proposed scheme, M = 3 x 4.55 kg, 0.1 cm step) on a plant with a resonance: the 9.1 kg
# added mass rides on a spring (LpmsmTwoMassPlant, fmus/two_mass/; docs/fmus.md "Replacing the plant").
include: fig7d-proposed.yaml
name: fig7d-two-mass
fmus: {plant: {fmu: two_mass_plant}}
