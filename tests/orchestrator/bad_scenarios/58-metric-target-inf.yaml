# expect: {dir}/58-metric-target-inf.yaml: metrics.rise_time_90.target: expected a finite number, got float inf
include: ../../../scenarios/fig3a-nominal-step.yaml
metrics: {rise_time_90: {target: .inf}}
