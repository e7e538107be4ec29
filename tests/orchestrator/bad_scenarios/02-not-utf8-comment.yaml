# expect: {dir}/02-not-utf8-comment.yaml: not UTF-8 text: byte 0xfc at offset 186 (line 3) cannot be decoded; save the file as UTF-8
include: ../../../scenarios/base-closed-loop.yaml
# rückwärts
stop_time: 0.2
