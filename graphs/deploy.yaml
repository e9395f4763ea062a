cmpflow: 1
extends: datasets.yaml
name: deploy
doc: >-
  CMP deployed (the paper's Table 2 row "CMP"): trained on the 5000-demonstration cube dataset of
  datasets.yaml (same node ids and seed, so the dataset is built once for both graphs), then a
  stream of episodes on held-out scenes: render -> CMP sample (force-space weights) ->
  localization network goal -> force-space MCS run in closed loop on the Baxter in Bullet (the
  DMP steps on the measured state, towards the localization network's goal) -> verdict ->
  outcome table beside the paper's. By default 50 scene configurations, each tried `tries` = 6
  times with a fresh CMP sample: 300 episodes, as the paper's Table 2. The ablations in
  graphs/ablation/ overlay this file; graphs/table2-ablation.yaml runs all four at once.
seed: 2024
# demos/train/val/test default to datasets.yaml's cubes_5000 values, so that the dataset's cache
# entry is shared with it; smaller values (e.g. --set demos=2200 --set train=1000 --set val=200
# --set test=1000) make a quicker, separate dataset.
# The localization network has its own epoch budget (its goal is what CMP's success hangs on).
# first_scene: the held-out scenes are scene.SampleScenes' scenes first_scene ... (0: the test
# scenes every table reports); deployment settings are chosen on a disjoint range, the validation
# scenes (--set first_scene=1000000, docs/results.md).
# The scripted grasp (docs/baxter.md, "Grasp failures"), chosen on the validation scenes: the
# closed-loop primitive runs to a pre-grasp point pregrasp_height over the goal and descends
# straight onto it; align_yaw turns every model's wrist so that the fingers close across the
# cube's sides (the yaw is read from the scene, as a pose estimate would give it); of the yaws
# that do (a square or round target has several), yaw_clearance picks one whose open fingers keep
# that much clearance from the neighbours, else the one that keeps the most; the descent is
# guarded (descent_retries: a finger landing on the target's rim stops it, and it comes down again
# 5 mm towards that finger; docs/baxter.md, "The yaw by clearance and the guarded
# descent").
# net_image_size: every network's input width (the LN's trunk is shared, so one size); the LN's
# goal precision is what CMP's grasps hang on (docs/learning.md, "Goal from the LN").
# objects, gap, margin: the object set of the training and the held-out scenes, the least gap
# between objects and the keep-out margin around each (scene.SampleScenes and the planner);
# graphs/table2-ablation-ycb.yaml sets them for the ycb set (the node ids keep their cube names).
args: {demos: 11000, train: 5000, val: 1000, test: 5000, episodes: 300, tries: 6, epochs: 30,
       ln_epochs: 40, net_image_size: 96, patience: 5, first_scene: 0, pregrasp_height: 0.08,
       align_yaw: true, yaw_clearance: 0.02, descent_retries: 3, objects: cubes, gap: 0.02,
       margin: 0.03}
remove: [cubes_1000_scenes, cubes_1000_render, cubes_1000_plan, cubes_1000_fit_position,
         cubes_1000_fit_force, cubes_1000, cubes_2000_scenes, cubes_2000_render, cubes_2000_plan,
         cubes_2000_fit_position, cubes_2000_fit_force, cubes_2000, ycb_1000_scenes,
         ycb_1000_render, ycb_1000_plan, ycb_1000_fit_position, ycb_1000_fit_force, ycb_1000,
         ycb_2000_scenes, ycb_2000_render, ycb_2000_plan, ycb_2000_fit_position,
         ycb_2000_fit_force, ycb_2000, ycb_5000_scenes, ycb_5000_render, ycb_5000_plan,
         ycb_5000_fit_position, ycb_5000_fit_force, ycb_5000]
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
  # docs/learning.md "Context trunk from the LN"), so the LN trains first.
  cubes_5000_cmp_force:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: force, epochs: "${epochs}", patience: "${patience}",
             image_size: "${net_image_size}"}
  cubes_5000_ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${patience}", image_size: "${net_image_size}"}
  # ---- held-out scenes (their own sampler id, so their own seed) ----
  scenes:
    type: scene.SampleScenes
    params: {objects: "${objects}", count: "${episodes}", demos_per_scene: "${tries}",
             image_size: "${image_size}", first: "${first_scene}", gap: "${gap}",
             margin: "${margin}"}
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
    inputs: {scene: scenes.scene, task: scenes.task, policy: cmp_policy.policy,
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
  cmp_curves:
    type: learning.TrainingCurves
    inputs: {model: cubes_5000_cmp_force.model}
  ln_curves:
    type: learning.TrainingCurves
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
             figure_3: cmp_curves.png, figure_4: ln_curves.png}
    params:
      title: "cmpflow: deployment on held-out scenes"
      intro: >-
        Trained on ${train} demonstrations (object set ${objects}) (at most ${epochs} epochs, the localization
        network ${ln_epochs}); ${episodes} episodes on held-out scenes, each scene configuration
        tried ${tries} times with fresh samples; executed on the simulated Baxter and judged
        success / unfeasible / wrong.
      captions: "Verdicts (%);CMP: the first episode of each verdict (top and side views, planned path blue, executed red or green);CMP training curves (loss, validation CLL per weight dimension);Localization network training curves (loss, validation error in px)"
outputs:
  cubes_1000: ~
  cubes_2000: ~
  ycb_1000: ~
  ycb_2000: ~
  ycb_5000: ~
  outcomes: comparison.table
  report: report.path
