# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
name: datasets
doc: >-
  The paper's datasets: numbered cubes (simulation) and YCB proxies, at 1000, 2000 and 5000
  training demonstrations, each with a validation split (a fifth of the training size) and a test
  split as large as the training split. Scenes are sampled, rendered, planned with OMPL
  RRT-Connect, fitted in position and force space, and written to one HDF5 file per set and size.
seed: 2024
include: [datasets/cubes-1000.yaml, datasets/cubes-2000.yaml, datasets/cubes-5000.yaml,
          datasets/ycb-1000.yaml, datasets/ycb-2000.yaml, datasets/ycb-5000.yaml]
