# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
include: [datasets/cubes-5000.yaml]
name: deploy
doc: >-
  CMP deployed (the paper's Table 2 row "CMP"): trained on the 5000-demonstration cube dataset
  (datasets/cubes-5000.yaml: same node ids and seed as datasets.yaml, so it is built once), then a
  stream of episodes on held-out scenes: render -> CMP sample (force-space weights) ->
  localization network goal -> force-space MCS run in closed loop on the Baxter in Bullet (the
  DMP steps on the measured state, towards the localization network's goal) -> verdict ->
  outcome table beside the paper's. By default 50 scene configurations, each tried `tries` = 6
  times with a fresh CMP sample: 300 episodes, as the paper's Table 2. The ablations in
  graphs/ablation/ overlay this file; graphs/table2-ablation.yaml runs all four at once.
seed: 2024
# demos, train, val, test: the training dataset's size (datasets/cubes-5000.yaml's by default, so
# its cache entry is shared); episodes, tries: held-out episodes, and the tries per scene
# configuration (each with a fresh sample); epochs, ln_epochs, patience: the weight models' and the
# localization network's epoch caps, and the early stopping's patience; net_image_size: every
# network's input width (the LN's trunk is shared, so one size); first_scene: the first held-out
# scene (0: the test scenes the tables report; 1000000: the validation scenes settings are chosen
# on); pregrasp_height: the pre-grasp point's height over the goal (m); align_yaw: turn the wrist
# so that the fingers close across the target's sides; yaw_clearance: the clearance to neighbours
# a yaw must keep to be chosen (m); descent_retries: how often a guarded descent comes down again;
# objects, gap, margin: the object set, the least gap between objects and the planner's keep-out
# margin (m); crop_window: the side of the square the yaw's crops cover (m); replicate: which
# training of several (0, 1, 2, ...: it enters only the trainings' seeds, so the dataset and the
# episodes stay the same; docs/results.md, "Table 2 over several trainings"). docs/baxter.md
# ("Grasp failures") and docs/results.md say how each was chosen.
args: {demos: 11000, train: 5000, val: 1000, test: 5000, episodes: 300, tries: 6, epochs: 30,
       ln_epochs: 40, net_image_size: 96, patience: 5, first_scene: 0, pregrasp_height: 0.08,
       align_yaw: true, yaw_clearance: 0.02, descent_retries: 3, objects: cubes, gap: 0.02,
       margin: 0.03, model_threads: 1, crop_window: 0.12, replicate: 0}
nodes:
  cubes_5000_scenes:
    params: {count: "${demos}", objects: "${objects}", gap: "${gap}", margin: "${margin}"}
  cubes_5000_plan:
    params: {margin: "${margin}"}
  cubes_5000:
    params: {train: "${train}", val: "${val}", test: "${test}", name: "${objects}-${train}"}
  # ---- training (ids shared with table2-ablation.yaml and the ablations: one cache entry; the
  # same ids as table1-cll.yaml, which trains at 64 px: with --set net_image_size=64 they share
  # its entries too) ----
  # The weight models take their first convolutions from the LN (learning.TrainCMP's `trunk`,
  # docs/learning.md "Context trunk from the LN"), so the LN trains first, on every core; each
  # weight model then on `model_threads` threads, as many at once as --threads holds (the core
  # budget; docs/learning.md "Training speed").
  cubes_5000_cmp_force:
    type: learning.TrainCMP
    threads: "${model_threads}"
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: force, epochs: "${epochs}", patience: "${patience}",
             replicate: "${replicate}",
             image_size: "${net_image_size}"}
  cubes_5000_ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${patience}",
             replicate: "${replicate}", image_size: "${net_image_size}"}
  # ---- held-out scenes (their own sampler id, so their own seed) ----
  scenes:
    type: scene.SampleScenes
    params: {objects: "${objects}", count: "${episodes}", demos_per_scene: "${tries}",
             image_size: "${image_size}", first: "${first_scene}", gap: "${gap}",
             margin: "${margin}"}
  # ---- the grasp perception, from the image alone: what the actor knows of the objects (the
  # target's grasp point and yaw modulo its symmetry, the neighbours' footprints; docs/baxter.md,
  # "World and actor"). Every row of Table 2 grasps from it; "- LN" removes only the LN's goal.
  cubes_5000_perception:  # the LN's layers + the neighbours' silhouettes (and a coarse yaw)
    type: learning.TrainPerception
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${patience}",
             replicate: "${replicate}", image_size: "${net_image_size}"}
  cubes_5000_crops:  # each demonstration's target cropped at a higher resolution (world side)
    type: scene.RenderCrops
    inputs: {dataset: cubes_5000.dataset}
    params: {window: "${crop_window}"}
  cubes_5000_yaw:  # the target's yaw from the crops' top views
    type: learning.TrainYaw
    inputs: {dataset: cubes_5000.dataset, crops: cubes_5000_crops.crops}
    params: {patience: "${patience}",
             replicate: "${replicate}"}
  sense:  # the perception network on the episode's image: target, grasp point, neighbours
    type: learning.Perceive
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_perception.model}
  look:  # the camera read at a higher resolution around the perceived grasp point
    type: scene.RenderCrop
    inputs: {scene: scenes.scene, perception: sense.perception}
    params: {window: "${crop_window}"}
  perceive:  # the target's yaw read from that crop: the perception every execution grasps from
    type: learning.RefineYaw
    inputs: {perception: sense.perception, crop: look.crop, task: scenes.task,
             model: cubes_5000_yaw.model}
  render:
    type: scene.Render
    inputs: {scene: scenes.scene, task: scenes.task}
  # ---- CMP: sample, localize, force-space MCS in closed loop on the Baxter ----
  cmp_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_cmp_force.model}
    params: {mode: sample}
  cmp_localize:
    type: learning.Localize
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_ln.model}
  cmp_policy:
    type: primitives.MakePolicy
    inputs: {weights: cmp_sample.weights, goal: cmp_localize.goal}
  cmp_execute:
    type: baxter.ExecutePolicy
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             policy: cmp_policy.policy,
             goal: cmp_localize.goal}
    params: {label: CMP, render: true, pregrasp_height: "${pregrasp_height}",
             descent_retries: "${descent_retries}", align_yaw: "${align_yaw}",
             yaw_clearance: "${yaw_clearance}"}
  cmp_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: cmp_execute.outcome}
    params: {label: CMP, title: "Outcomes on held-out scenes, simulated Baxter"}
  cmp_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: cmp_execute.outcome, picture: cmp_execute.picture}
    params: {file: cmp_verdicts.png}
  cmp_integrate:  # the sampled weights rolled out open loop: the path the videos overlay
    type: primitives.Integrate
    inputs: {weights: cmp_sample.weights, goal: cmp_localize.goal}
    params: {start: [0.40, 0.30, 0.145]}
  cmp_videos:
    type: baxter.EpisodeVideos
    inputs: {outcome: cmp_execute.outcome, image: render.image, path: cmp_integrate.trajectory}
  cmp_curves:
    type: eval.TrainingCurves
    inputs: {model: cubes_5000_cmp_force.model}
  ln_curves:
    type: eval.TrainingCurves
    inputs: {model: cubes_5000_ln.model}
  # ---- report: the ablations rewire comparison.table and the figures to their own ----
  comparison:
    type: eval.PaperComparison
    inputs: {table: cmp_outcomes.table}
    params: {paper: table2, title: "Table 2: outcomes (ours, simulated Baxter; paper, real Baxter)"}
  bars:
    type: eval.BarChart
    inputs: {table: comparison.table}
    params: {columns: "success %,success % (paper),unfeasible %,unfeasible % (paper),wrong %,wrong % (paper)",
             max: 100, file: outcomes.png}
  report:
    type: eval.Report
    inputs: {table_1: comparison.table, figure_1: bars.png, figure_2: cmp_gallery.png,
             figure_3: cmp_curves.png, figure_4: ln_curves.png, video_1: cmp_videos.success,
             video_2: cmp_videos.unfeasible, video_3: cmp_videos.wrong}
    params:
      title: "cmpflow: deployment on held-out scenes"
      intro: >-
        Trained on ${train} demonstrations (object set ${objects}) (at most ${epochs} epochs, the localization
        network ${ln_epochs}); ${episodes} episodes on held-out scenes, each scene configuration
        tried ${tries} times with fresh samples; executed on the simulated Baxter and judged
        success / unfeasible / wrong.
      captions: "Verdicts (%);CMP: the first episode of each verdict (top and side views, planned path blue, executed red or green);CMP training curves (loss, validation CLL per weight dimension);Localization network training curves (loss, validation error in px)"
      video_captions: "CMP, the first success;CMP, the first unfeasible episode;CMP, the first wrong episode"
outputs:
  outcomes: comparison.table
  report: report.path
