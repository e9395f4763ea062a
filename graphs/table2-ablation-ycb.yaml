# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
extends: table2-ablation.yaml
name: table2-ablation-ycb
doc: >-
  Table 2 on the ten YCB objects, as the paper's real-robot ablation was ("Ten objects are used
  from YCB object set"): table2-ablation.yaml's four models, trained on 5000 ycb demonstrations
  and deployed on 300 held-out ycb episodes (50 configurations x 6 tries, about 30 per object).
  Only the object set and its clearances differ; the node ids keep the cube graph's names
  (cubes_5000_*), so this overlay stays three arguments long -- here they hold the ycb data.
# gap and margin as datasets.yaml's ycb_gap / ycb_margin (the open fingers' clearance to the tall
# objects' sides).
args: {objects: ycb, gap: 0.035, margin: 0.05}
