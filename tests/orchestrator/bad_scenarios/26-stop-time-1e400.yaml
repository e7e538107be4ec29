# expect: {dir}/26-stop-time-1e400.yaml: stop_time: expected a finite duration, got inf
include: ../../../scenarios/base-closed-loop.yaml
stop_time: 1e400
