# yaml-language-server: $schema=../../../schemas/graph.schema.json
# an unknown param name (cnt for count): invalid
cmpflow: 1
name: bad-name
args: {count: 10}
nodes:
  range:
    type: examples.Range
    params: {cnt: 10}
  summary:
    type: examples.Summary
    inputs: {x: range.x}
