# expect: {dir}/33-base-step-nan.yaml: master.base_step: cannot read 'nan' as a duration; expected e.g. 1e-3, '1/30000', '1 ms' or '30 kHz'
include: ../../../scenarios/base-closed-loop.yaml
master: {base_step: nan}
