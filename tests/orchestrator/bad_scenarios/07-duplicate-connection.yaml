# expect: {dir}/07-duplicate-connection.yaml: connections.plant.f_load: duplicate key, set at line 4 and again at line 5; give each key once
include: ../../../scenarios/base-closed-loop.yaml
connections:
  plant.f_load: controller.iq_c
  plant.f_load: observer.iq_ref
