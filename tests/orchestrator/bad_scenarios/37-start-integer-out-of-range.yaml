# expect: {dir}/37-start-integer-out-of-range.yaml: fmus.observer.start.identify: observer.identify is Integer, a 32-bit integer: 3000000000 is out of its range -2147483648 to 2147483647
include: ../../../scenarios/base-closed-loop.yaml
fmus: {observer: {start: {identify: 3000000000}}}
