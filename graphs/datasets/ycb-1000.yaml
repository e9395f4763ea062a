# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  The YCB proxies (the paper's "YCB") dataset with 1000 training demonstrations: scenes sampled,
  rendered, planned (OMPL), fitted in position and force space, written to one HDF5 file with
  train, validation and test splits. Included by datasets.yaml, table1-cll.yaml and deploy.yaml,
  with the same node ids and params, so the dataset is built once for all of them.
include: [settings.yaml]
nodes:
  ycb_1000_scenes:
    type: scene.SampleScenes
    params: {objects: ycb, count: 2200, image_size: "${image_size}", gap: "${ycb_gap}",
             margin: "${ycb_margin}"}
  ycb_1000_render:
    type: scene.Render
    inputs: {scene: ycb_1000_scenes.scene, task: ycb_1000_scenes.task}
  ycb_1000_plan:
    type: scene.PlanDemonstration
    inputs: {scene: ycb_1000_scenes.scene, task: ycb_1000_scenes.task}
    params: {planner: "${planner}", samples: "${samples}", noise: "${noise}",
             margin: "${ycb_margin}", max_iterations: "${ycb_iterations}"}
  ycb_1000_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: ycb_1000_plan.trajectory}
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  ycb_1000_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: ycb_1000_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
  ycb_1000:
    type: scene.BuildDataset
    inputs:
      scene: ycb_1000_scenes.scene
      task: ycb_1000_scenes.task
      image: ycb_1000_render.image
      trajectory: ycb_1000_plan.trajectory
      goal: ycb_1000_plan.goal
      weights_position: ycb_1000_fit_position.weights
      weights_force: ycb_1000_fit_force.weights
    params: {train: 1000, val: 200, test: 1000, name: ycb-1000}
outputs:
  ycb_1000: ycb_1000.dataset
