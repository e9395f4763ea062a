# yaml-language-server: $schema=../../../schemas/graph.schema.json
# an unknown node type: invalid
cmpflow: 1
name: bad-type
args: {count: 10}
nodes:
  range:
    type: examples.Rnage
    params: {count: 10}
  summary:
    type: examples.Summary
    inputs: {x: range.x}
