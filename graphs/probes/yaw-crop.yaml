# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-yaw-crop
doc: >-
  Is the target's yaw seen in a crop of the camera at a higher resolution? The cube dataset of
  1000 training demonstrations at 128 px (datasets/cubes-1000.yaml), each demonstration's target
  cropped at `factor` times the camera's resolution in a `window`-metre square around its grasp
  point moved by up to `jitter` (the localization's error), a yaw network trained on the crops'
  top views (learning.TrainYaw), judged on the validation split's crops (learning.EvaluateYaw:
  the yaw error modulo the shape's symmetry against the grasp's 25-degree tolerance,
  docs/baxter.md). docs/learning.md ("The yaw from a crop") quotes it; the whole image's
  perception is graphs/probes/perception-resolution.yaml.
include: [../datasets/cubes-1000.yaml]
seed: 2024
args: {factor: 4.0, window: 0.12, jitter: 0.015, epochs: 40, patience: 8}
nodes:
  # the demonstrations' crops (the world's side: it draws the scenes the dataset stores)
  crops:
    type: scene.RenderCrops
    inputs: {dataset: cubes_1000.dataset}
    params: {factor: "${factor}", window: "${window}", jitter: "${jitter}", splits: "train,val"}
  # the yaw network, on the crops' top views and the scenes' true yaws
  yaw:
    type: learning.TrainYaw
    inputs: {dataset: cubes_1000.dataset, crops: crops.crops}
    params: {epochs: "${epochs}", patience: "${patience}"}
  # its error on the validation split's crops, per class and overall
  seen:
    type: learning.EvaluateYaw
    inputs: {dataset: cubes_1000.dataset, crops: crops.crops, model: yaw.model}
    params: {split: val}
  report:  # the table as report/report.md and CSV
    type: eval.Report
    inputs: {table_1: seen.table}
    params: {title: "The target's yaw from a crop (validation split)",
             intro: "Crops at ${factor} times the camera's resolution, a ${window}-m window, centres jittered by up to ${jitter} m."}
outputs:
  seen: seen.table
  report: report.path
