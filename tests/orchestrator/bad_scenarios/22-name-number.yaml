# expect: {dir}/22-name-number.yaml: name: expected a string, got int 42
include: ../../../scenarios/base-closed-loop.yaml
name: 42
