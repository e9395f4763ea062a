# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-yaw-tolerance
doc: >-
  How much error in the target's perceived yaw does the scripted grasp tolerate? The planner's own
  demonstrations (a perfect approach), fitted and executed as in ycb-demos.yaml, on validation
  scenes, with a ground-truth perception whose target yaw is off by 0, 5, 10, 15, 25 and 45
  degrees (the neighbours stay true). The yaw error a learned perception must stay under, per
  shape: a cube's grasp repeats every 90 degrees (45 is the worst error), a box's every 180, a
  round solid's yaw does not matter. docs/baxter.md ("How much yaw error the grasp tolerates")
  quotes it; --set objects=ycb gap=0.035 margin=0.05 for the YCB set.
seed: 2024
args: {objects: cubes, gap: 0.02, margin: 0.03, count: 100}
nodes:
  scenes:  # validation scene range (first: 1000000), as the deploy graphs' validation runs
    type: scene.SampleScenes
    params: {objects: "${objects}", count: "${count}", image_size: 96, first: 1000000,
             gap: "${gap}", margin: "${margin}"}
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
  # One perception, execution and count per yaw error (degrees).
  perceive_0:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
  perceive_5:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {yaw_error: 5}
  perceive_10:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {yaw_error: 10}
  perceive_15:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {yaw_error: 15}
  perceive_25:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {yaw_error: 25}
  perceive_45:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {yaw_error: 45}
  execute_0:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive_0.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "yaw error 0°", align_yaw: true, yaw_clearance: 0.02}
  execute_5:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive_5.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "yaw error 5°", align_yaw: true, yaw_clearance: 0.02}
  execute_10:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive_10.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "yaw error 10°", align_yaw: true, yaw_clearance: 0.02}
  execute_15:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive_15.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "yaw error 15°", align_yaw: true, yaw_clearance: 0.02}
  execute_25:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive_25.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "yaw error 25°", align_yaw: true, yaw_clearance: 0.02}
  execute_45:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive_45.perception,
             trajectory: demo_reconstruct.trajectory}
    params: {label: "yaw error 45°", align_yaw: true, yaw_clearance: 0.02}
  outcomes_0:
    type: eval.OutcomeTable
    inputs: {outcome: execute_0.outcome}
  outcomes_5:
    type: eval.OutcomeTable
    inputs: {outcome: execute_5.outcome}
  outcomes_10:
    type: eval.OutcomeTable
    inputs: {outcome: execute_10.outcome}
  outcomes_15:
    type: eval.OutcomeTable
    inputs: {outcome: execute_15.outcome}
  outcomes_25:
    type: eval.OutcomeTable
    inputs: {outcome: execute_25.outcome}
  outcomes_45:
    type: eval.OutcomeTable
    inputs: {outcome: execute_45.outcome}
  tolerance:
    type: eval.MergeTables
    inputs: {a: outcomes_0.table, b: outcomes_5.table, c: outcomes_10.table,
             d: outcomes_15.table, e: outcomes_25.table, f: outcomes_45.table}
    params: {title: "The planner's demonstrations executed with the target's yaw perceived off"}
outputs:
  tolerance: tolerance.table
