# expect: {dir}/17-name-escapes.yaml: name: expected a run name that is one folder name: up to 100 letters, digits, '.', '_', '+' or '-', starting with a letter or digit, got str '../escaped'
include: ../../../scenarios/base-closed-loop.yaml
name: ../escaped
