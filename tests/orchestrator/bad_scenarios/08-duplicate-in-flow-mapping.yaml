# expect: {dir}/08-duplicate-in-flow-mapping.yaml: record.interval: duplicate key, set twice at line 3; give each key once
include: ../../../scenarios/base-closed-loop.yaml
record: {interval: 1 ms, interval: 2 ms}
