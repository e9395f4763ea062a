# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  The numbered cubes (the paper's "sim") dataset with 2000 training demonstrations: scenes sampled,
  rendered, planned (OMPL), fitted in position and force space, written to one HDF5 file with
  train, validation and test splits. Included by datasets.yaml, table1-cll.yaml and deploy.yaml,
  with the same node ids and params, so the dataset is built once for all of them.
include: [settings.yaml]
nodes:
  cubes_2000_scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: 4400, image_size: "${image_size}"}
  cubes_2000_render:
    type: scene.Render
    inputs: {scene: cubes_2000_scenes.scene, task: cubes_2000_scenes.task}
  cubes_2000_plan:
    type: scene.PlanDemonstration
    inputs: {scene: cubes_2000_scenes.scene, task: cubes_2000_scenes.task}
    params: {planner: "${planner}", samples: "${samples}", noise: "${noise}"}
  cubes_2000_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: cubes_2000_plan.trajectory}
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  cubes_2000_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: cubes_2000_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
  cubes_2000:
    type: scene.BuildDataset
    inputs:
      scene: cubes_2000_scenes.scene
      task: cubes_2000_scenes.task
      image: cubes_2000_render.image
      trajectory: cubes_2000_plan.trajectory
      goal: cubes_2000_plan.goal
      weights_position: cubes_2000_fit_position.weights
      weights_force: cubes_2000_fit_force.weights
    params: {train: 2000, val: 400, test: 2000, name: cubes-2000}
outputs:
  cubes_2000: cubes_2000.dataset
