# expect: {dir}/55-event-value-nan.yaml: events.mass.value: expected a finite number, got float nan
include: ../../../scenarios/base-closed-loop.yaml
events: {mass: {at: 0.1, set: plant.M, value: .nan}}
