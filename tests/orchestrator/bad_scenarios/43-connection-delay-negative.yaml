# expect: {dir}/43-connection-delay-negative.yaml: connections.plant.iq_ref.delay: expected a non-negative duration, got '-2 ms'
include: ../../../scenarios/base-closed-loop.yaml
connections: {plant.iq_ref: {from: observer.iq_ref, delay: -2 ms}}
