# parts/rate-1kHz.yaml for a case of the proposed scheme (parts/proposed.yaml): the identifier FMU sampled at
# the same 1 kHz (it takes one sample per step and the command of the previous sample, so it must run at
# the observer's rate).  E.g. include: [fig7d-proposed.yaml, parts/rate-1kHz-proposed.yaml].
include: rate-1kHz.yaml
fmus:
  identifier:
    step: 1/1000
    start: {Ts: 0.001}
