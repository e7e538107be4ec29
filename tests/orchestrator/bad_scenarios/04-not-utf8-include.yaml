# expect: {dir}/data/latin1-base.yaml: not UTF-8 text: byte 0xe9 at offset 31 (line 2) cannot be decoded; save the file as UTF-8
include: data/latin1-base.yaml
