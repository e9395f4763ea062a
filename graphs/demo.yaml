# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
name: demo
doc: >-
  The main job, small enough for two cores: a small cube dataset (sampled, rendered, planned with
  OMPL, fitted in position and force space); NN, CMP with z ~ N(0, I), CMP and the localization
  network trained briefly; trajectories generated for held-out scenes (their own sampler, so their
  own seed) and executed on the simulated Baxter: NN and CMP − LN execute their position-space
  trajectory, CMP runs its force-space sample in closed loop towards the localization network's
  goal, and the planner's own demonstration is the reference. Every execution grasps from what a
  perception network trained on the same data sees in the image (the wrist's yaw, the neighbours). The report has the outcomes beside the paper's
  Table 2, the CLL of the test split, the trajectories over the scene images and the verdict bars.
seed: 2024
# time_law and reference as in datasets.yaml: the planner's constant-speed paths re-timed
# rest-to-rest, and the force-space weights fitted against a minimum-jerk start-goal line.
# The localization network gets more epochs: its goal is what CMP's success hangs on.
args: {demos: 1300, train: 1000, val: 200, test: 100, episodes: 24, image_size: 64, kernels: 15,
       time_law: min_jerk, reference: min_jerk, epochs: 20, ln_epochs: 40, patience: 5,
       model_threads: 1}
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
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
  data_fit_force:
    type: primitives.FitWeights
    inputs: {trajectory: data_plan.trajectory}
    params: {kernels: "${kernels}", space: force, time_law: "${time_law}",
             reference: "${reference}"}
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
  # What the robot perceives, from the image alone (the actor's only view of the objects: the
  # target's grasp point and yaw modulo its symmetry, the neighbours' footprints; docs/baxter.md,
  # "World and actor"): the grasp perception trained below finds the target and the neighbours,
  # then the camera is read at 8 times the image's resolution around the target (`look`), and the
  # yaw network reads the target's yaw from that crop. Every execution grasps from it.
  sense:
    type: learning.Perceive
    inputs: {image: render.image, task: scenes.task, model: train_perception.model}
  look:
    type: scene.RenderCrop
    inputs: {scene: scenes.scene, perception: sense.perception}
    params: {factor: 8}
  perceive:
    type: learning.RefineYaw
    inputs: {perception: sense.perception, crop: look.crop, task: scenes.task,
             model: train_yaw.model}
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
    params: {kernels: "${kernels}", space: position, time_law: "${time_law}"}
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
  # ---- the models, trained briefly (the weight models' first convolutions from the LN) ----
  # The LN trains first, on every core; the four weight models then on `model_threads` each, so
  # that they share the cores (the scheduler's core budget) instead of oversubscribing them.
  train_nn:
    type: learning.TrainNN
    threads: "${model_threads}"
    inputs: {dataset: data.dataset, trunk: train_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}"}
  train_cmp_n01:
    type: learning.TrainCMP
    threads: "${model_threads}"
    inputs: {dataset: data.dataset, trunk: train_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}"}
  train_cmp:
    type: learning.TrainCMP
    threads: "${model_threads}"
    inputs: {dataset: data.dataset, trunk: train_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}"}
  train_cmp_force:
    type: learning.TrainCMP
    threads: "${model_threads}"
    inputs: {dataset: data.dataset, trunk: train_ln.model}
    params: {space: force, epochs: "${epochs}", patience: "${patience}"}
  train_perception:  # the grasp perception: the LN's layers + the yaw and the neighbours' maps
    type: learning.TrainPerception
    inputs: {dataset: data.dataset}
    params: {epochs: "${ln_epochs}", patience: "${patience}"}
  perception_error:  # what the perception sees of the test split, against the scenes' truth
    type: learning.EvaluatePerception
    inputs: {model: train_perception.model, dataset: data.dataset}
  crops:  # each demonstration's target, the camera read at 8 times the image's resolution
    type: scene.RenderCrops
    inputs: {dataset: data.dataset}
    params: {factor: 8, splits: "train,val,test"}
  train_yaw:  # the target's yaw from the crops' top views
    type: learning.TrainYaw
    inputs: {dataset: data.dataset, crops: crops.crops}
    params: {patience: "${patience}"}
  yaw_error:  # what it sees of the test split's crops, against the scenes' truth
    type: learning.EvaluateYaw
    inputs: {dataset: data.dataset, crops: crops.crops, model: train_yaw.model}
    params: {split: test}
  train_ln:
    type: learning.TrainLN
    inputs: {dataset: data.dataset}
    params: {epochs: "${ln_epochs}", patience: "${patience}"}
  # ---- CLL of the test split (Table 1's metric) ----
  nn_cll:
    type: learning.EvaluateCLL
    threads: "${model_threads}"
    inputs: {model: train_nn.model, dataset: data.dataset}
    params: {label: "NN"}
  cmp_n01_cll:
    type: learning.EvaluateCLL
    threads: "${model_threads}"
    inputs: {model: train_cmp_n01.model, dataset: data.dataset}
    params: {label: "CMP, z ~ N(0, I)"}
  cmp_cll:
    type: learning.EvaluateCLL
    threads: "${model_threads}"
    inputs: {model: train_cmp.model, dataset: data.dataset}
    params: {label: "CMP, learned prior"}
  cll:
    type: eval.MergeTables
    inputs: {a: nn_cll.table, b: cmp_n01_cll.table, c: cmp_cll.table}
    params: {title: "CLL log p(w | c, t) of the test demonstrations (position weights)"}
  # ---- NN: its prediction executed as the trajectory ----
  nn_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: train_nn.model}
  nn_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: nn_sample.weights}
  nn_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: nn_reconstruct.trajectory}
    params: {label: NN, render: true, align_yaw: true, yaw_clearance: 0.02}
  nn_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: nn_execute.outcome}
    params: {label: NN}
  # ---- CMP with z ~ N(0, I): for the figure ----
  n01_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: train_cmp_n01.model}
  n01_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: n01_sample.weights}
  # ---- CMP − LN: a position-space sample executed as the trajectory ----
  noln_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: train_cmp.model}
  noln_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: noln_sample.weights}
  noln_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: noln_reconstruct.trajectory}
    params: {label: "CMP − LN", align_yaw: true, yaw_clearance: 0.02}
  noln_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: noln_execute.outcome}
    params: {label: "CMP − LN"}
  # ---- CMP: force-space sample, localization-network goal, DMP in closed loop on the Baxter ----
  # The scripted grasp as in deploy.yaml: a pre-grasp 8 cm over the goal, then straight down, and
  # the wrist turned to the cube (every model's execution turns it).
  cmp_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: train_cmp_force.model}
  cmp_localize:
    type: learning.Localize
    inputs: {image: render.image, task: scenes.task, model: train_ln.model}
  cmp_integrate:  # the same sample rolled out open loop, for the figure
    type: primitives.Integrate
    inputs: {weights: cmp_sample.weights, goal: cmp_localize.goal}
    params: {start: [0.40, 0.30, 0.145]}
  cmp_policy:
    type: primitives.MakePolicy
    inputs: {weights: cmp_sample.weights, goal: cmp_localize.goal}
  cmp_execute:
    type: baxter.ExecutePolicy
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             policy: cmp_policy.policy,
             goal: cmp_localize.goal}
    params: {label: CMP, render: true, pregrasp_height: 0.08, descent_retries: 3,
             align_yaw: true, yaw_clearance: 0.02}
  cmp_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: cmp_execute.outcome}
    params: {label: CMP}
  # ---- the report ----
  outcome_table:
    type: eval.MergeTables
    inputs: {a: nn_outcomes.table, b: noln_outcomes.table, c: cmp_outcomes.table,
             d: demo_outcomes.table}
    params: {title: "Outcomes on held-out scenes (simulated Baxter)"}
  comparison:
    type: eval.PaperComparison
    inputs: {table: outcome_table.table}
    params: {paper: table2, title: "Outcomes on held-out scenes: ours (simulated) and the paper's (real Baxter)"}
  outcome_bars:
    type: eval.BarChart
    inputs: {table: outcome_table.table}
    params: {columns: "success %,unfeasible %,wrong %", max: 100, file: outcomes.png}
  trajectories:
    type: eval.TrajectoryFigure
    inputs: {image: render.image, a: nn_reconstruct.trajectory, b: n01_reconstruct.trajectory,
             c: cmp_integrate.trajectory, goal: cmp_localize.goal}
    params: {labels: "NN,CMP z~N(0;I),CMP", max_images: 8, columns: 4}
  cmp_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: cmp_execute.outcome, picture: cmp_execute.picture}
    params: {file: cmp_verdicts.png}
  nn_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: nn_execute.outcome, picture: nn_execute.picture}
    params: {file: nn_verdicts.png}
  cmp_videos:
    type: baxter.EpisodeVideos
    inputs: {outcome: cmp_execute.outcome, image: render.image, path: cmp_integrate.trajectory}
  cmp_curves:
    type: eval.TrainingCurves
    inputs: {model: train_cmp_force.model}
  ln_curves:
    type: eval.TrainingCurves
    inputs: {model: train_ln.model}
  report:
    type: eval.Report
    inputs:
      table_1: comparison.table
      table_2: cll.table
      table_3: perception_error.table
      table_4: yaw_error.table
      figure_1: trajectories.png
      figure_2: outcome_bars.png
      figure_3: cmp_gallery.png
      figure_4: nn_gallery.png
      figure_5: cmp_curves.png
      figure_6: ln_curves.png
      video_1: cmp_videos.success
      video_2: cmp_videos.unfeasible
      video_3: cmp_videos.wrong
    params:
      title: cmpflow demo
      intro: >-
        A small cube dataset (${train} training demonstrations), models trained for at most
        ${epochs} epochs (the localization network ${ln_epochs}), ${episodes} held-out scenes executed on the simulated Baxter (IK, joint
        motors, grasp, lift, return) and judged. "Demonstration (RBF fit)" is the planner's own
        path for the same scene, through its RBF weights: what the executor does with a perfect
        model. At this size the numbers are a smoke test, not the paper's experiment (see
        docs/results.md).
      captions: "Trajectories over held-out scene images: NN, CMP with z ~ N(0, I), CMP (to the localization network's goal, marked);Verdicts of the executed episodes (%);CMP: the first episode of each verdict (top and side views, planned path blue, executed red or green);NN: the first episode of each verdict;CMP (force space) training curves (loss, validation CLL per weight dimension);Localization network training curves (loss, validation error in px)"
      video_captions: "CMP, the first success;CMP, the first unfeasible episode;CMP, the first wrong episode"
outputs:
  dataset: data.dataset
  outcomes: comparison.table
  cll: cll.table
  report: report.path
