# expect: {dir}/29-stop-time-unknown-unit.yaml: stop_time: unknown unit 'mss' in '300 mss'; expected one of s, ms, us, µs, ns, min, Hz, kHz, MHz
include: ../../../scenarios/base-closed-loop.yaml
stop_time: 300 mss
