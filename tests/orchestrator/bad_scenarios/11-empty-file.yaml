# expect: {dir}/11-empty-file.yaml: (top level): empty scenario: expected a mapping with at least stop_time and fmus
