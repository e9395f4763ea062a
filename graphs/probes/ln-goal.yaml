# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-ln-goal
doc: >-
  How precise is the localization network's goal, and what moves it? Two LNs trained on the same
  dataset file (scene.BuildDataset's, e.g. a run's ycb_5000/ycb-5000.h5), `base` with
  coordinate weight `base_coord` (1, the default until issue 7's fifth session) and `variant` with `coord` (the weight of the soft-argmax coordinate
  term beside the per-pixel BCE against the box mask); each scored on the validation split, per
  target class, with the tail that fails grasps (over 2 cm). docs/learning.md, "Goal from the LN",
  quotes its runs.
seed: 2024
args: {dataset: runs/ycb-5000.h5, size: 64, epochs: 40, patience: 5, base_coord: 1.0, coord: 100.0,
       split: val}
nodes:
  data:
    type: scene.LoadDataset
    params: {path: "${dataset}"}
  base:
    type: learning.TrainLN
    inputs: {dataset: data.dataset}
    params: {epochs: "${epochs}", patience: "${patience}", image_size: "${size}",
             coord_weight: "${base_coord}"}
  variant:
    type: learning.TrainLN
    inputs: {dataset: data.dataset}
    params: {epochs: "${epochs}", patience: "${patience}", image_size: "${size}",
             coord_weight: "${coord}"}
  base_error:
    type: learning.EvaluateLocalization
    inputs: {model: base.model, dataset: data.dataset}
    params: {split: "${split}", by_class: true}
  variant_error:
    type: learning.EvaluateLocalization
    inputs: {model: variant.model, dataset: data.dataset}
    params: {split: "${split}", by_class: true}
  report:
    type: eval.Report
    inputs: {table_1: base_error.table, table_2: variant_error.table}
    params: {title: "Localization error: coord_weight ${base_coord} (base) and ${coord} (variant)",
             intro: "Dataset ${dataset}, LN input ${size} px, split ${split}."}
outputs:
  base: base_error.table
  variant: variant_error.table
  report: report.path
