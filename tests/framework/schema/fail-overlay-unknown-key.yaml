# yaml-language-server: $schema=../../../schemas/graph.schema.json
# an overlay node with a key a node cannot have: invalid
cmpflow: 1
name: overlay-bad
extends: ../../../graphs/examples/numbers.yaml
nodes:
  range:
    parms: {count: 20}
