# yaml-language-server: $schema=../../../schemas/graph.schema.json
# a string (not ${...}) for an int param: invalid
cmpflow: 1
name: bad-kind
args: {count: 10}
nodes:
  range:
    type: examples.Range
    params: {count: ten}
  summary:
    type: examples.Summary
    inputs: {x: range.x}
