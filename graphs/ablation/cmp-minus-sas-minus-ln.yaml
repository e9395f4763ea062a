# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../deploy.yaml
name: ablation-cmp-minus-sas-minus-ln
doc: >-
  Table 2, row "CMP − SAS − LN": as "CMP − LN" (position-space weights executed as the
  trajectory, no localization network), and the context embedding without Spatial Soft-Argmax
  (the last feature map, flattened).
remove: [cubes_5000_cmp_force, cmp_sample, cmp_localize, cmp_policy,
         cmp_execute, cmp_outcomes, cmp_gallery, cmp_curves, cmp_integrate, cmp_videos]
nodes:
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
  nosas_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: nosas_execute.outcome, picture: nosas_execute.picture}
    params: {file: nosas_verdicts.png}
  nosas_videos:
    type: baxter.EpisodeVideos
    inputs: {outcome: nosas_execute.outcome, image: render.image, path: nosas_reconstruct.trajectory}
  nosas_curves:
    type: eval.TrainingCurves
    inputs: {model: cubes_5000_cmp_nosas.model}
  comparison:
    inputs: {table: nosas_outcomes.table}
  report:
    inputs: {figure_2: nosas_gallery.png, figure_3: nosas_curves.png, video_1: nosas_videos.success,
             video_2: nosas_videos.unfeasible, video_3: nosas_videos.wrong}
    params:
      captions: "Verdicts (%);CMP − SAS − LN: the first episode of each verdict (top and side views, planned path blue, executed red or green);CMP − SAS − LN training curves (loss, validation CLL per weight dimension);Localization network training curves, its trunk shared (loss, validation error in px)"
      video_captions: "CMP − SAS − LN, the first success;CMP − SAS − LN, the first unfeasible episode;CMP − SAS − LN, the first wrong episode"
