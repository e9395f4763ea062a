# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: dataset-5000
doc: >-
  The 5,000-demonstration cube dataset alone (graphs/datasets/cubes-5000.yaml: 11,000 scenes
  sampled, rendered, planned, fitted in position and force space, written to one HDF5 file), for
  the benchmark of its synthesis over many ranks (tests/benchmarks/framework/dist_dataset.sh).
include: [../datasets/cubes-5000.yaml]
