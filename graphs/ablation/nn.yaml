# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../deploy.yaml
name: ablation-nn
doc: >-
  Table 2, row "NN" (Pervez et al. 2017): the same context network regresses position-space
  weights directly (MSE); its prediction is executed as the trajectory. No latent, no
  localization network.
remove: [cubes_5000_cmp_force, cmp_sample, cmp_localize, cmp_policy,
         cmp_execute, cmp_outcomes, cmp_gallery, cmp_curves, cmp_integrate, cmp_videos]
nodes:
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
  nn_gallery:
    type: eval.VerdictGallery
    inputs: {outcome: nn_execute.outcome, picture: nn_execute.picture}
    params: {file: nn_verdicts.png}
  nn_videos:
    type: baxter.EpisodeVideos
    inputs: {outcome: nn_execute.outcome, image: render.image, path: nn_reconstruct.trajectory}
  nn_curves:
    type: eval.TrainingCurves
    inputs: {model: cubes_5000_nn.model}
  comparison:
    inputs: {table: nn_outcomes.table}
  report:
    inputs: {figure_2: nn_gallery.png, figure_3: nn_curves.png, video_1: nn_videos.success,
             video_2: nn_videos.unfeasible, video_3: nn_videos.wrong}
    params:
      captions: "Verdicts (%);NN: the first episode of each verdict (top and side views, planned path blue, executed red or green);NN training curves (loss, validation CLL per weight dimension);Localization network training curves, its trunk shared (loss, validation error in px)"
      video_captions: "NN, the first success;NN, the first unfeasible episode;NN, the first wrong episode"
