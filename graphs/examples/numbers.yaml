# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: numbers
doc: The framework on its own - a stream of noisy numbers, squared in parallel, summarised
seed: 1
args: {count: 1000, noise: 0.1}
nodes:
  range:
    type: examples.Range
    params: {count: "${count}", start: 0.0, step: 0.001, noise: "${noise}"}
  square:
    type: examples.Power
    inputs: {x: range.x}
    params: {exponent: 2}
  summary:
    type: examples.Summary
    inputs: {x: square.y}
  report:
    type: examples.Report
    inputs: {mean: summary.mean, std: summary.std, count: summary.count}
    params: {title: "Squares of noisy numbers"}
outputs:
  mean: summary.mean
  report: report.path
