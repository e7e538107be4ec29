# expect: {dir}/18-name-absolute.yaml: name: expected a run name that is one folder name: up to 100 letters, digits, '.', '_', '+' or '-', starting with a letter or digit, got str '/tmp/elsewhere'
include: ../../../scenarios/base-closed-loop.yaml
name: /tmp/elsewhere
