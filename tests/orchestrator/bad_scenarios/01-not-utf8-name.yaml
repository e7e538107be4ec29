# expect: {dir}/01-not-utf8-name.yaml: not UTF-8 text: byte 0xe9 at offset 189 (line 3) cannot be decoded; save the file as UTF-8
include: ../../../scenarios/base-closed-loop.yaml
name: café
