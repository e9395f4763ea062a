# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  The YCB proxies (the paper's "YCB") dataset with 5000 training demonstrations: scenes sampled,
  rendered, planned (OMPL), fitted in position and force space, written to one HDF5 file with
  train, validation and test splits. Included by datasets.yaml, table1-cll.yaml and deploy.yaml,
  with the same node ids and params, so the dataset is built once for all of them.
include: [settings.yaml]
nodes:
  ycb_5000_scenes:
    type: scene.SampleScenes
    params: {objects: ycb, count: 11000, image_size: "${image_size}", gap: "${ycb_gap}",
             margin: "${ycb_margin}"}
  ycb_5000_render:
    type: scene.Render
    inputs: {scene: ycb_5000_scenes.scene, task: ycb_5000_scenes.task}
  ycb_5000_plan:
    type: scene.PlanDemonstration
    inputs: {scene: ycb_5000_scenes.scene, task: ycb_5000_scenes.task}
    params: {planner: "${planner}", samples: "${samples}", noise: "${noise}",
             margin: "${ycb_margin}", max_iterations: "${ycb_iterations}"}
  ycb_5000_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: ycb_5000_plan.trajectory}
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  ycb_5000_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: ycb_5000_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
  ycb_5000:
    type: scene.BuildDataset
    inputs:
      scene: ycb_5000_scenes.scene
      task: ycb_5000_scenes.task
      image: ycb_5000_render.image
      trajectory: ycb_5000_plan.trajectory
      goal: ycb_5000_plan.goal
      weights_position: ycb_5000_fit_position.weights
      weights_force: ycb_5000_fit_force.weights
    params: {train: 5000, val: 1000, test: 5000, name: ycb-5000}
outputs:
  ycb_5000: ycb_5000.dataset
