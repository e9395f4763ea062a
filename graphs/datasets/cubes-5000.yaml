# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  The numbered cubes (the paper's "sim") dataset with 5000 training demonstrations: scenes sampled,
  rendered, planned (OMPL), fitted in position and force space, written to one HDF5 file with
  train, validation and test splits. Included by datasets.yaml, table1-cll.yaml and deploy.yaml,
  with the same node ids and params, so the dataset is built once for all of them.
include: [settings.yaml]
nodes:
  cubes_5000_scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: 11000, image_size: "${image_size}"}
  cubes_5000_render:
    type: scene.Render
    inputs: {scene: cubes_5000_scenes.scene, task: cubes_5000_scenes.task}
  cubes_5000_plan:
    type: scene.PlanDemonstration
    inputs: {scene: cubes_5000_scenes.scene, task: cubes_5000_scenes.task}
    params: {planner: "${planner}", samples: "${samples}", noise: "${noise}"}
  cubes_5000_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: cubes_5000_plan.trajectory}
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  cubes_5000_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: cubes_5000_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
  cubes_5000:
    type: scene.BuildDataset
    inputs:
      scene: cubes_5000_scenes.scene
      task: cubes_5000_scenes.task
      image: cubes_5000_render.image
      trajectory: cubes_5000_plan.trajectory
      goal: cubes_5000_plan.goal
      weights_position: cubes_5000_fit_position.weights
      weights_force: cubes_5000_fit_force.weights
    params: {train: 5000, val: 1000, test: 5000, name: cubes-5000}
outputs:
  cubes_5000: cubes_5000.dataset
