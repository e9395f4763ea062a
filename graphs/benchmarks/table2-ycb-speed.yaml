# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../table2-ablation-ycb.yaml
name: table2-ycb-speed
doc: >-
  The wall-time benchmark of issue 18 (docs/benchmarks.md, "Table 2 in minutes"): Table 2 on the
  YCB objects with the settings it had when the bar was set (one training per row, the weight
  models capped at 30 epochs, the LN at 40, 5000 training demonstrations at 96 px, 300 episodes),
  written out here so that later changes to the table's graph do not move the benchmark. Run it
  from an empty cache on an idle machine:
  cmpflow run graphs/benchmarks/table2-ycb-speed.yaml --threads 2 --cache EMPTY_DIR --out DIR
args: {demos: 11000, train: 5000, val: 1000, test: 5000, episodes: 300, tries: 6, epochs: 30,
       ln_epochs: 40, net_image_size: 96, patience: 5, first_scene: 0, pregrasp_height: 0.08,
       align_yaw: true, yaw_clearance: 0.02, descent_retries: 3, objects: ycb, gap: 0.035,
       margin: 0.05, model_threads: 1}
