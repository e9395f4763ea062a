# The stock graph examples/numbers.yaml (found by name through the graph search path), with this
# plugin's node added: a histogram of the squares beside the stock summary.
cmpflow: 1
extends: cmpflow:examples/numbers.yaml
name: histogram-of-squares
args: {bins: 10, hi: 0.5}
nodes:
  histogram:
    type: histogram.Count
    inputs: {x: square.y}
    params: {bins: "${bins}", lo: 0.0, hi: "${hi}"}
outputs:
  histogram: histogram.histogram
  outside: histogram.outside
