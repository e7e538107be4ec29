# expect: {dir}/41-connection-offset-quoted-1e400.yaml: connections.plant.iq_ref.offset: expected a finite number, got str '1e400'
include: ../../../scenarios/base-closed-loop.yaml
connections: {plant.iq_ref: {from: observer.iq_ref, offset: '1e400'}}
