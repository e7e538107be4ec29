# expect: {dir}/61-order-unknown-and-missing.yaml: master.order: no FMU named 'observr'; did you mean 'observer'?; must list every FMU once; missing observer
include: ../../../scenarios/base-closed-loop.yaml
master: {order: [controller, observr, plant]}
