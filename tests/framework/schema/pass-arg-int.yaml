# yaml-language-server: $schema=../../../schemas/graph.schema.json
# an int param given as ${arg}: valid (the arg is resolved before the param is checked)
cmpflow: 1
name: arg-int
args: {count: 10}
nodes:
  range:
    type: examples.Range
    params: {count: "${count}", step: 0.5}
  summary:
    type: examples.Summary
    inputs: {x: range.x}
