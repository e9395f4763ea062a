# yaml-language-server: $schema=../../../schemas/graph.schema.json
# an overlay: a graph extending another overrides a node's params, without repeating its type
cmpflow: 1
name: overlay
extends: ../../../graphs/examples/numbers.yaml
nodes:
  range:
    params: {count: 20, noise: "${noise}"}
  square:
    threads: "${threads}"
