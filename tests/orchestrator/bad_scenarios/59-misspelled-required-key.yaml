# expect: {dir}/59-misspelled-required-key.yaml: stop_tme: unknown key; did you mean 'stop_time'? (allowed: include, name, description, stop_time, master, fmus, connections, inputs, events, record, metrics)
stop_tme: 0.3
fmus: {plant: {fmu: plant, step: 1/30000}}
