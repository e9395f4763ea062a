# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-ycb-demos
doc: >-
  Can the simulated Baxter execute the planner's own ycb demonstrations? Scenes as
  graphs/datasets.yaml samples ycb ones (its clearances; validation scene range), each planned,
  fitted with RBF weights and executed with the wrist turned to the object: what the executor does
  with a perfect model. docs/scene.md ("Object sets") quotes it: 98.0 % of 200 with the current
  set. --set objects=<set> and the clearances try others.
seed: 2024
args: {objects: ycb, gap: 0.035, margin: 0.05, count: 200}
nodes:
  scenes:
    type: scene.SampleScenes
    params: {objects: "${objects}", count: "${count}", image_size: 96, first: 1000000, gap: "${gap}",
             margin: "${margin}"}
  # What the robot perceived (the actor's only view of the objects: the target's yaw, the
  # neighbours). For now the scene's ground truth, which a learned perception replaces
  # (docs/baxter.md, "World and actor").
  perceive:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
  demo_plan:
    type: scene.PlanDemonstration
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {margin: "${margin}"}
  demo_fit:
    type: primitives.FitWeights
    inputs: {trajectory: demo_plan.trajectory}
    params: {kernels: 15, space: position, time_law: min_jerk}
  demo_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: demo_fit.weights}
  demo_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "Demonstration (RBF fit)", align_yaw: true, yaw_clearance: 0.02}
  demo_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: demo_execute.outcome}
outputs:
  outcomes: demo_outcomes.table
