# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
extends: deploy.yaml
include: [rows/best-of-s.yaml]
name: table2-ablation
doc: >-
  The paper's Table 2 in one run: the four models of graphs/ablation/ side by side on the same
  held-out episodes (deploy.yaml's `scenes`, so every model sees the same 50 configurations and
  the same targets). Every branch uses the node ids and params of its ablation file, so a run of
  an ablation file and a run of this graph share their cache entries (datasets, models, episodes).
  Rows: NN, CMP − SAS − LN, CMP − LN, CMP; columns: success / unfeasible / wrong in %, the
  paper's (real Baxter) beside ours (simulated Baxter). Beyond the paper, a fifth row: "CMP,
  best of S" (rows/best-of-s.yaml), paired with CMP by episode (report's second table).
nodes:
  # ---- NN (graphs/ablation/nn.yaml) ----
  cubes_5000_nn:
    type: learning.TrainNN
    threads: "${model_threads}"
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             replicate: "${replicate}",
             image_size: "${net_image_size}"}
  nn_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_nn.model}
  nn_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: nn_sample.weights}
  nn_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: nn_reconstruct.trajectory}
    params: {label: NN, render: true, align_yaw: "${align_yaw}",
             yaw_clearance: "${yaw_clearance}"}
  nn_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: nn_execute.outcome}
    params: {label: NN, title: "Outcomes on held-out scenes, simulated Baxter"}
  # ---- CMP − SAS − LN (graphs/ablation/cmp-minus-sas-minus-ln.yaml) ----
  cubes_5000_cmp_nosas:
    type: learning.TrainCMP
    threads: "${model_threads}"
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, spatial_softmax: false, gsnn_weight: 0.5, epochs: "${epochs}",
             patience: "${patience}",
             replicate: "${replicate}",
             image_size: "${net_image_size}"}
  nosas_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_cmp_nosas.model}
    params: {mode: sample}
  nosas_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: nosas_sample.weights}
  nosas_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: nosas_reconstruct.trajectory}
    params: {label: "CMP − SAS − LN", render: true, align_yaw: "${align_yaw}",
             yaw_clearance: "${yaw_clearance}"}
  nosas_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: nosas_execute.outcome}
    params: {label: "CMP − SAS − LN", title: "Outcomes on held-out scenes, simulated Baxter"}
  # ---- CMP − LN (graphs/ablation/cmp-minus-ln.yaml) ----
  # The position-space CVAEs are trained with Sohn et al.'s hybrid objective (gsnn_weight): their
  # samples are executed as they are, with no goal to converge to (docs/learning.md).
  cubes_5000_cmp_gsnn:
    type: learning.TrainCMP
    threads: "${model_threads}"
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    # gsnn_weight 0.3 chosen on the validation scenes (0.3 / 0.5 / 0.8: 85.3 / 83.3 / 67.3 %,
    # docs/results.md); CMP − SAS − LN keeps 0.5.
    params: {space: position, gsnn_weight: 0.3, epochs: "${epochs}", patience: "${patience}",
             replicate: "${replicate}",
             image_size: "${net_image_size}"}
  noln_sample:
    type: learning.SampleWeights
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_cmp_gsnn.model}
    params: {mode: sample}
  noln_reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: noln_sample.weights}
  noln_execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: noln_reconstruct.trajectory}
    params: {label: "CMP − LN", render: true, align_yaw: "${align_yaw}",
             yaw_clearance: "${yaw_clearance}"}
  noln_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: noln_execute.outcome}
    params: {label: "CMP − LN", title: "Outcomes on held-out scenes, simulated Baxter"}
  nn_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: nn_execute.outcome, picture: nn_execute.picture}
    params: {file: nn_verdicts.png}
  noln_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: noln_execute.outcome, picture: noln_execute.picture}
    params: {file: noln_verdicts.png}
  # ---- CMP: deploy.yaml's own branch (cmp_*) ----
  # ---- Table 2 ----
  table2:
    type: eval.MergeTables
    inputs: {a: nn_outcomes.table, b: nosas_outcomes.table, c: noln_outcomes.table,
             d: cmp_outcomes.table, e: best_outcomes.table}
    params: {title: "Table 2: outcomes on held-out scenes"}
  comparison:
    inputs: {table: table2.table}
  report:
    inputs: {table_2: best_paired.table, figure_5: nn_gallery.png, figure_6: noln_gallery.png}
    params:
      title: "cmpflow: Table 2, ablation on the simulated Baxter"
      captions: "Verdicts (%);CMP: the first episode of each verdict (top and side views, planned path blue, executed red or green);CMP training curves (loss, validation CLL per weight dimension);Localization network training curves (loss, validation error in px);NN: the first episode of each verdict;CMP − LN: the first episode of each verdict"
      intro: >-
        Four models trained on the same ${train} demonstrations (object set ${objects}) (at most ${epochs} epochs,
        the localization network ${ln_epochs}), each deployed on the same ${episodes} held-out
        episodes (each scene configuration tried ${tries} times with fresh samples) and judged
        success / unfeasible / wrong. Ours: simulated Baxter; the paper's: the real robot (5000
        demonstrations, 300 episodes).
outputs:
  table2: comparison.table
  best_of_s: best_paired.table
