# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../table2-ablation.yaml
name: table2-family-crowded
doc: >-
  A held-out scene family harder than the training distribution: 7 to 9 objects on the table
  (the datasets have 3 to 7), so the target has more and closer neighbours. Table 2's four models
  as trained (the same cache entries), only the held-out scenes change. Overlay any Table 2
  graph the same way (e.g. extends: ../table2-ablation-ycb.yaml for YCB).
nodes:
  scenes:  # the held-out scenes only; the datasets keep 3 to 7 objects
    params: {min_objects: 7, max_objects: 9}
