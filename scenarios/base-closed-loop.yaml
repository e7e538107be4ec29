# The paper's closed loop (Su & Liaw 2006), the base every case scenario includes.
#
#   controller (1 kHz) --iq_c--> observer (1 kHz) --iq_ref--> plant (30 kHz current loop)
#        ^   ^                     ^   ^                          |
#        |   +---- dM_hat, dD_hat -+   +------------ x, v --------+
#        +--------------------------------------------- x, v -----+
#
# Gauss-Seidel in the order controller -> observer -> plant: the controller samples
# x(t_k), v(t_k) from the plant's step that ended at t_k, its command reaches the observer
# and the plant in the same tick (the controller and observer hold their outputs over
# their 1 ms step).  dM_hat/dD_hat run against the order: the controller uses the
# estimate of the previous sample.  The pythonfmu FMUs declare no output dependencies
# (FMI: "depends on all inputs"), so a derived order would report an algebraic loop:
# the order is explicit.
#
# The plant runs its 30 kHz current loop inside each 1 ms communication step (30 sub-steps):
# its outputs at 1 ms are byte-identical to those of 1/30000 s communication steps
# (tests/system/test_shipped_rates.py), at a thirtieth of the FMI calls.
# fig3a-current-30kHz.yaml steps it at 1/30000 s to record the current inside the sample.
#
# As the base: nominal mass, 2DOF controller only (w = 0, identifier off), no command.  The proposed
# scheme (parts/proposed.yaml) adds a fourth FMU, the identifier, first in the order, and feeds the
# controller's dM_hat, dD_hat from it in the same sample.
name: base-closed-loop
description: closed loop at nominal mass, 2DOF controller only, no command
stop_time: 0.3
master:
  algorithm: gauss-seidel
  order: [controller, observer, plant]
fmus:
  plant:
    fmu: plant
    step: 1 ms
  controller:
    fmu: controller
    step: 1 ms
  observer:
    fmu: observer
    step: 1 ms
    start:
      w: 0.0
      identify: 0
connections:
  observer.iq_c: controller.iq_c
  plant.iq_ref: observer.iq_ref
  controller.x: plant.x
  controller.v: plant.v
  observer.x: plant.x
  observer.v: plant.v
  controller.dM_hat: observer.dM_hat
  controller.dD_hat: observer.dD_hat
inputs:
  controller.x_cmd: 0.0
  plant.f_load: 0.0
record:
  interval: 1 ms
  variables:
    - controller.x_cmd
    - plant.x
    - plant.v
    - plant.iq
    - controller.x_ref
    - controller.e_x
    - controller.iq_c
    - observer.iq_ref
    - plant.iq_ref
    - observer.iq_comp
    - observer.eps_d
    - observer.dM_hat
    - observer.dD_hat
