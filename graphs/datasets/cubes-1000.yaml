# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  The numbered cubes (the paper's "sim") dataset with 1000 training demonstrations: scenes sampled,
  rendered, planned (OMPL), fitted in position and force space, written to one HDF5 file with
  train, validation and test splits. Included by datasets.yaml, table1-cll.yaml and deploy.yaml,
  with the same node ids and params, so the dataset is built once for all of them.
include: [settings.yaml]
nodes:
  cubes_1000_scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: 2200, image_size: "${image_size}"}
  cubes_1000_render:
    type: scene.Render
    inputs: {scene: cubes_1000_scenes.scene, task: cubes_1000_scenes.task}
  cubes_1000_plan:
    type: scene.PlanDemonstration
    inputs: {scene: cubes_1000_scenes.scene, task: cubes_1000_scenes.task}
    params: {planner: "${planner}", samples: "${samples}", noise: "${noise}"}
  cubes_1000_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: cubes_1000_plan.trajectory}
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  cubes_1000_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: cubes_1000_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
  cubes_1000:
    type: scene.BuildDataset
    inputs:
      scene: cubes_1000_scenes.scene
      task: cubes_1000_scenes.task
      image: cubes_1000_render.image
      trajectory: cubes_1000_plan.trajectory
      goal: cubes_1000_plan.goal
      weights_position: cubes_1000_fit_position.weights
      weights_force: cubes_1000_fit_force.weights
    params: {train: 1000, val: 200, test: 1000, name: cubes-1000}
outputs:
  cubes_1000: cubes_1000.dataset
