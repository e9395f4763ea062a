cmpflow: 1
name: demo
doc: >-
  The main job, small enough for two cores: a cube dataset is sampled, rendered, planned with
  OMPL and fitted; held-out scenes (a different sampler, so a different seed) are planned, their
  demonstrations fitted and reconstructed from RBF weights and executed on the simulated Baxter;
  a report shows the trajectories over the scene images and the verdicts.
seed: 2024
args: {demos: 520, train: 400, val: 80, test: 40, episodes: 12, image_size: 64, kernels: 15}
nodes:
  # ---- the training data: a small cube dataset (demos = train + val + test) ----
  data_scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: "${demos}", image_size: "${image_size}"}
  data_render:
    type: scene.Render
    inputs: {scene: data_scenes.scene, task: data_scenes.task}
  data_plan:
    type: scene.PlanDemonstration
    inputs: {scene: data_scenes.scene, task: data_scenes.task}
  data_fit_position:
    type: primitives.FitWeights
    inputs: {trajectory: data_plan.trajectory}
    params: {kernels: "${kernels}", space: position}
  data_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: data_plan.trajectory}
    params: {kernels: "${kernels}", space: force}
  data:
    type: scene.BuildDataset
    inputs:
      scene: data_scenes.scene
      task: data_scenes.task
      image: data_render.image
      trajectory: data_plan.trajectory
      goal: data_plan.goal
      weights_position: data_fit_position.weights
      weights_force: data_fit_force.weights
    params: {train: "${train}", val: "${val}", test: "${test}", name: demo-cubes}
  # ---- held-out scenes: the episodes ----
  scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: "${episodes}", image_size: "${image_size}"}
  render:
    type: scene.Render
    inputs: {scene: scenes.scene, task: scenes.task}
  # ---- the planner's own demonstration, through its RBF weights, on the Baxter ----
  demo_plan:
    type: scene.PlanDemonstration
    inputs: {scene: scenes.scene, task: scenes.task}
  demo_fit:
    type: primitives.FitWeights
    inputs: {trajectory: demo_plan.trajectory}
    params: {kernels: "${kernels}", space: position}
  demo_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: demo_fit.weights}
  demo_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, trajectory: demo_reconstruct.trajectory}
    params: {label: "Demonstration (RBF fit)"}
  demo_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: demo_execute.outcome}
  # ---- the report ----
  outcome_table:
    type: eval.MergeTables
    inputs: {a: demo_outcomes.table}
    params: {title: "Outcomes on held-out scenes (simulated Baxter)"}
  outcome_bars:
    type: eval.BarChart
    inputs: {table: outcome_table.table}
    params: {columns: "success %,unfeasible %,wrong %", max: 100, file: outcomes.png}
  trajectories:
    type: eval.TrajectoryFigure
    inputs: {image: render.image, a: demo_plan.trajectory, b: demo_reconstruct.trajectory}
    params: {labels: "planned (OMPL),RBF reconstruction", max_images: 8, columns: 4}
  report:
    type: eval.Report
    inputs:
      table_1: outcome_table.table
      figure_1: trajectories.png
      figure_2: outcome_bars.png
    params:
      title: cmpflow demo
      intro: >-
        Held-out cube scenes; trajectories drawn over the scene images, then executed on the
        simulated Baxter (IK, joint motors, grasp, lift, return) and judged.
      captions: "Trajectories over held-out scene images;Verdicts of the executed episodes (%)"
outputs:
  dataset: data.dataset
  outcomes: outcome_table.table
  report: report.path
