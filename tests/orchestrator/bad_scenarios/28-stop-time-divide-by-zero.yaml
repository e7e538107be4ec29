# expect: {dir}/28-stop-time-divide-by-zero.yaml: stop_time: '1/0' divides by zero
include: ../../../scenarios/base-closed-loop.yaml
stop_time: 1/0
