# expect: {dir}/15-fmus-empty-mapping.yaml: fmus: expected at least one FMU instance, got dict {}
stop_time: 0.3
fmus: {}
