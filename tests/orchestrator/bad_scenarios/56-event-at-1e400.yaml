# expect: {dir}/56-event-at-1e400.yaml: events.mass.at: expected a duration from 1e-15 s to 1e+15 s, got '1e400'
include: ../../../scenarios/base-closed-loop.yaml
events: {mass: {at: '1e400', set: plant.M, value: 13.65}}
