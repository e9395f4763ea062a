# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-perception-resolution
doc: >-
  Does the grasp perception see the target's yaw when the target has more pixels? A cube dataset
  like the demo's (1000 training demonstrations) rendered at 128 px, the perception trained at a
  64-px and at a 128-px input, each judged on the validation split by learning.EvaluatePerception
  (yaw error modulo the symmetry against the tolerance the grasp has, docs/baxter.md). The demo's
  64-px perception guesses the yaw (median error 25.8 degrees, chance 22.5); docs/learning.md
  ("Grasp perception") quotes this probe.
seed: 2024
args: {demos: 1300, train: 1000, val: 200, test: 100, objects: cubes, epochs: 40, patience: 5}
nodes:
  scenes:
    type: scene.SampleScenes
    params: {objects: "${objects}", count: "${demos}", image_size: 128}
  render:
    type: scene.Render
    inputs: {scene: scenes.scene, task: scenes.task}
  plan:
    type: scene.PlanDemonstration
    inputs: {scene: scenes.scene, task: scenes.task}
  data:
    type: scene.BuildDataset
    inputs: {scene: scenes.scene, task: scenes.task, image: render.image,
             trajectory: plan.trajectory, goal: plan.goal}
    params: {train: "${train}", val: "${val}", test: "${test}", name: perception-probe}
  perception_64:
    type: learning.TrainPerception
    inputs: {dataset: data.dataset}
    params: {image_size: 64, epochs: "${epochs}", patience: "${patience}"}
  perception_128:
    type: learning.TrainPerception
    inputs: {dataset: data.dataset}
    params: {image_size: 128, epochs: "${epochs}", patience: "${patience}"}
  seen_64:
    type: learning.EvaluatePerception
    inputs: {model: perception_64.model, dataset: data.dataset}
    params: {split: val, by_class: false}
  seen_128:
    type: learning.EvaluatePerception
    inputs: {model: perception_128.model, dataset: data.dataset}
    params: {split: val, by_class: false}
  report:  # the two tables as report/report.md and CSV
    type: eval.Report
    inputs: {table_1: seen_64.table, table_2: seen_128.table}
    params: {title: "Grasp perception at 64 and 128 px (validation split)",
             intro: "Table 1: the perception trained at a 64-px input; table 2: at 128 px."}
outputs:
  seen_64: seen_64.table
  seen_128: seen_128.table
  report: report.path
