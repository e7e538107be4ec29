# expect: {dir}/32-record-interval-tiny.yaml: record.interval: expected a duration from 1e-15 s to 1e+15 s, got '1e-400'
include: ../../../scenarios/base-closed-loop.yaml
record: {interval: '1e-400'}
