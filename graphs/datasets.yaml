cmpflow: 1
name: datasets
doc: >-
  The paper's datasets: numbered cubes (simulation) and YCB proxies, at 1000, 2000 and 5000
  training demonstrations, each with a validation split (a fifth of the training size) and a test
  split as large as the training split. Scenes are sampled, rendered, planned with OMPL
  RRT-Connect, fitted in position and force space, and written to one HDF5 file per set and size.
seed: 2024
# time_law: the planner's paths are resampled by arc length (constant speed, not at rest at the
# ends); re-timed rest-to-rest (min_jerk) a DMP reproduces them within 0.2 mm (docs/primitives.md).
# reference: the force-space weights are fitted against a minimum-jerk line from the start to the
# goal (the DMP's spring tracks it), so they hold only how a path departs from that line and a
# sample run to the localization network's goal bends no hook at the table (docs/primitives.md,
# "Reference"); `none` is the paper's eq. 4 as written.
# ycb_gap, ycb_margin: YCB objects stand up to 21 cm tall, so the gripper's open fingers (their
# outer faces 4.9 cm from the tool's axis) meet a neighbour's side wherever the path passes it,
# not only in the descent as over 5-cm cubes: the ycb scenes keep 3.5 cm between objects and the
# planner 5 cm around each (measured on the planner's own demonstrations executed on the Baxter:
# neighbours touched in 8 of 200 episodes with the cubes' 2 / 3 cm, 2 of 200 with these).
# ycb_iterations: the planner's budget for ycb scenes, where a tall neighbour by the edge of the
# arm's reach leaves narrow passages (one ycb_1000 scene needed more than 4 x 20000 iterations).
args: {image_size: 128, samples: 100, kernels: 15, noise: 0.01, planner: rrtconnect, time_law: min_jerk,
       reference: min_jerk, ycb_gap: 0.035, ycb_margin: 0.05, ycb_iterations: 200000}
nodes:
  # ---- cubes, 1000 training demonstrations ----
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
  # ---- cubes, 2000 training demonstrations ----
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
  # ---- cubes, 5000 training demonstrations ----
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
  # ---- ycb, 1000 training demonstrations ----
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
  # ---- ycb, 2000 training demonstrations ----
  ycb_2000_scenes:
    type: scene.SampleScenes
    params: {objects: ycb, count: 4400, image_size: "${image_size}", gap: "${ycb_gap}",
             margin: "${ycb_margin}"}
  ycb_2000_render:
    type: scene.Render
    inputs: {scene: ycb_2000_scenes.scene, task: ycb_2000_scenes.task}
  ycb_2000_plan:
    type: scene.PlanDemonstration
    inputs: {scene: ycb_2000_scenes.scene, task: ycb_2000_scenes.task}
    params: {planner: "${planner}", samples: "${samples}", noise: "${noise}",
             margin: "${ycb_margin}", max_iterations: "${ycb_iterations}"}
  ycb_2000_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: ycb_2000_plan.trajectory}
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  ycb_2000_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: ycb_2000_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
  ycb_2000:
    type: scene.BuildDataset
    inputs:
      scene: ycb_2000_scenes.scene
      task: ycb_2000_scenes.task
      image: ycb_2000_render.image
      trajectory: ycb_2000_plan.trajectory
      goal: ycb_2000_plan.goal
      weights_position: ycb_2000_fit_position.weights
      weights_force: ycb_2000_fit_force.weights
    params: {train: 2000, val: 400, test: 2000, name: ycb-2000}
  # ---- ycb, 5000 training demonstrations ----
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
  cubes_1000: cubes_1000.dataset
  cubes_2000: cubes_2000.dataset
  cubes_5000: cubes_5000.dataset
  ycb_1000: ycb_1000.dataset
  ycb_2000: ycb_2000.dataset
  ycb_5000: ycb_5000.dataset
