# expect: {dir}/57-event-value-bool-for-real.yaml: events.seed.value: type mismatch: observer.excitation is Real, expected a number, got True
include: ../../../scenarios/base-closed-loop.yaml
events: {seed: {at: 0.1, set: observer.excitation, value: true}}
