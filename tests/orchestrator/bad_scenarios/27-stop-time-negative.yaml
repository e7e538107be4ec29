# expect: {dir}/27-stop-time-negative.yaml: stop_time: expected a positive duration, got -1
include: ../../../scenarios/base-closed-loop.yaml
stop_time: -1
