# parts/rate-2kHz.yaml for a case of the proposed scheme (parts/proposed.yaml): the identifier FMU sampled at
# the same 2 kHz (it takes one sample per step and the command of the previous sample, so it must run at
# the observer's rate).  E.g. include: [fig7d-proposed.yaml, parts/rate-2kHz-proposed.yaml].
include: rate-2kHz.yaml
fmus:
  identifier:
    step: 1/2000
    start: {Ts: 0.0005}
