# expect: {dir}/13-top-level-list.yaml: (top level): expected a mapping of scenario keys, got list
- stop_time: 0.3
