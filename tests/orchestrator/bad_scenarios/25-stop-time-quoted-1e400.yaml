# expect: {dir}/25-stop-time-quoted-1e400.yaml: stop_time: expected a duration from 1e-15 s to 1e+15 s, got '1e400'
include: ../../../scenarios/base-closed-loop.yaml
stop_time: '1e400'
