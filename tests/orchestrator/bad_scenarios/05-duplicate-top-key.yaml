# expect: {dir}/05-duplicate-top-key.yaml: stop_time: duplicate key, set at line 3 and again at line 4; give each key once
include: ../../../scenarios/base-closed-loop.yaml
stop_time: 0.2
stop_time: 0.4
