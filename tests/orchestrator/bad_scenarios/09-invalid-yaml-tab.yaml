# expect: {dir}/09-invalid-yaml-tab.yaml: invalid YAML at line 4, column 1: found character '\t' that cannot start any token
include: ../../../scenarios/base-closed-loop.yaml
fmus:
	plant: {step: 1 ms}
