# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-yaw-crop-ycb
doc: >-
  The yaw from a crop on the YCB objects, whose boxes are larger than the cubes: the ycb dataset
  of 1000 training demonstrations (datasets/ycb-1000.yaml), cropped over a 12-cm and a 20-cm
  window (the cracker box is 16 cm long), a yaw network trained on each, judged on the
  validation split (per class against the grasp's tolerance: 25 degrees, 15 for the cracker box;
  docs/baxter.md). The window the Table 2 YCB graph uses is chosen here, on validation
  demonstrations. docs/learning.md ("The yaw from a crop") quotes it.
include: [../datasets/ycb-1000.yaml]
seed: 2024
args: {factor: 4.0, jitter: 0.015, epochs: 40, patience: 8}
nodes:
  crops_12:  # 12-cm window
    type: scene.RenderCrops
    inputs: {dataset: ycb_1000.dataset}
    params: {factor: "${factor}", window: 0.12, jitter: "${jitter}", splits: "train,val"}
  yaw_12:
    type: learning.TrainYaw
    inputs: {dataset: ycb_1000.dataset, crops: crops_12.crops}
    params: {epochs: "${epochs}", patience: "${patience}"}
  seen_12:
    type: learning.EvaluateYaw
    inputs: {dataset: ycb_1000.dataset, crops: crops_12.crops, model: yaw_12.model}
    params: {split: val}
  crops_20:  # 20-cm window
    type: scene.RenderCrops
    inputs: {dataset: ycb_1000.dataset}
    params: {factor: "${factor}", window: 0.20, jitter: "${jitter}", splits: "train,val"}
  yaw_20:
    type: learning.TrainYaw
    inputs: {dataset: ycb_1000.dataset, crops: crops_20.crops}
    params: {epochs: "${epochs}", patience: "${patience}"}
  seen_20:
    type: learning.EvaluateYaw
    inputs: {dataset: ycb_1000.dataset, crops: crops_20.crops, model: yaw_20.model}
    params: {split: val}
  report:  # both tables as report/report.md and CSV
    type: eval.Report
    inputs: {table_1: seen_12.table, table_2: seen_20.table}
    params: {title: "The yaw of YCB targets from a crop (validation split)",
             intro: "Table 1: a 12-cm window; table 2: a 20-cm window; crops at ${factor} times the camera's resolution, centres jittered by up to ${jitter} m."}
outputs:
  seen_12: seen_12.table
  seen_20: seen_20.table
  report: report.path
