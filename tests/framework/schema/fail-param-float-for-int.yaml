# yaml-language-server: $schema=../../../schemas/graph.schema.json
# a float for an int param: invalid
cmpflow: 1
name: bad-int
args: {count: 10}
nodes:
  range:
    type: examples.Range
    params: {count: 2.5}
  summary:
    type: examples.Summary
    inputs: {x: range.x}
