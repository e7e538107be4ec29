# expect: {dir}/34-start-nan.yaml: fmus.observer.start.w: expected a finite number, got float nan
include: ../../../scenarios/base-closed-loop.yaml
fmus: {observer: {start: {w: .nan}}}
