cmpflow: 1
extends: examples/numbers.yaml
name: demo
doc: >-
  The main job. Until the CMP pipeline lands (issue 7), the framework's own example: a stream of
  noisy numbers squared in parallel and summarised into a report.
