# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../deploy.yaml
name: ablation-cmp-minus-ln
doc: >-
  Table 2, row "CMP − LN": no localization network, so no goal for the force-space MCS. CMP is
  trained on position-space weights and its sample is executed as the trajectory itself (the MCS
  as trajectory solver, tau = Phi^T w); the goal is wherever the generated path ends.
remove: [cubes_5000_cmp_force, cmp_sample, cmp_localize, cmp_policy,
         cmp_execute, cmp_outcomes, cmp_gallery, cmp_curves, cmp_integrate, cmp_videos]
nodes:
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
  noln_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: noln_execute.outcome, picture: noln_execute.picture}
    params: {file: noln_verdicts.png}
  noln_videos:
    type: baxter.EpisodeVideos
    inputs: {outcome: noln_execute.outcome, image: render.image, path: noln_reconstruct.trajectory}
  noln_curves:
    type: eval.TrainingCurves
    inputs: {model: cubes_5000_cmp_gsnn.model}
  comparison:
    inputs: {table: noln_outcomes.table}
  report:
    inputs: {figure_2: noln_gallery.png, figure_3: noln_curves.png, video_1: noln_videos.success,
             video_2: noln_videos.unfeasible, video_3: noln_videos.wrong}
    params:
      captions: "Verdicts (%);CMP − LN: the first episode of each verdict (top and side views, planned path blue, executed red or green);CMP − LN training curves (loss, validation CLL per weight dimension);Localization network training curves, its trunk shared (loss, validation error in px)"
      video_captions: "CMP − LN, the first success;CMP − LN, the first unfeasible episode;CMP − LN, the first wrong episode"
