# expect: {dir}/40-connection-gain-nan.yaml: connections.plant.iq_ref.gain: expected a finite number, got float nan
include: ../../../scenarios/base-closed-loop.yaml
connections: {plant.iq_ref: {from: observer.iq_ref, gain: .nan}}
