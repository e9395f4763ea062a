# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
name: table1-cll
doc: >-
  The paper's Table 1: conditional log-likelihood log p(w | c, t) of the test demonstrations'
  position-space RBF weights, for NN, CMP with z ~ N(0, I) and CMP with the learned prior, trained
  on each dataset of datasets.yaml (cubes = the paper's "sim", ycb = its "YCB"; 1000, 2000, 5000
  demonstrations) with early stopping on the validation CLL, and scored on the test split (as
  large as the training split) with S importance samples. The cubes_5000 dataset has the ids and
  params of deploy.yaml's / table2-ablation.yaml's, so it is built once for both.
seed: 2024
# The six datasets first, then the six columns and the tables (a column also includes its
# dataset; each fragment is merged once).
include: [datasets/cubes-1000.yaml, datasets/cubes-2000.yaml, datasets/cubes-5000.yaml,
          datasets/ycb-1000.yaml, datasets/ycb-2000.yaml, datasets/ycb-5000.yaml,
          table1/cubes-1000.yaml, table1/cubes-2000.yaml, table1/cubes-5000.yaml,
          table1/ycb-1000.yaml, table1/ycb-2000.yaml, table1/ycb-5000.yaml, table1/report.yaml]
# The datasets are intermediate results here, not outputs.
outputs:
  cubes_1000: ~
  cubes_2000: ~
  cubes_5000: ~
  ycb_1000: ~
  ycb_2000: ~
  ycb_5000: ~
