# expect: {dir}/12-only-comments.yaml: (top level): empty scenario: expected a mapping with at least stop_time and fmus
# nothing here yet
