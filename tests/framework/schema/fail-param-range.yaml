# yaml-language-server: $schema=../../../schemas/graph.schema.json
# an int param above its maximum: invalid
cmpflow: 1
name: bad-range
args: {count: 10}
nodes:
  range:
    type: examples.Range
    params: {count: 1000000000}
  summary:
    type: examples.Summary
    inputs: {x: range.x}
