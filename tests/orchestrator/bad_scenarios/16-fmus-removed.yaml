# expect: {dir}/16-fmus-removed.yaml: fmus: required key is missing
include: ../../../scenarios/base-closed-loop.yaml
fmus: null
