# expect: {dir}/24-stop-time-inf.yaml: stop_time: expected a finite duration, got inf
include: ../../../scenarios/base-closed-loop.yaml
stop_time: .inf
