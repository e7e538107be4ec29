# expect: {dir}/23-stop-time-nan.yaml: stop_time: expected a finite duration, got nan
include: ../../../scenarios/base-closed-loop.yaml
stop_time: .nan
