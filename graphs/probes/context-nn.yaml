# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: probe-context-nn
doc: >-
  Does the context network learn where the target is? NN (learning.TrainNN) on a dataset file of
  scene.BuildDataset, with early stopping off (patience > epochs) so that the training loss and the
  validation CLL of every epoch are in the log, optionally with the trunk taken from a localization
  network trained on the same file (wire nn.trunk: ln.model) or another initial soft-argmax
  temperature. docs/learning.md, "Known problems", quotes its runs on a 1000-demonstration cube
  file (the one `deploy.yaml --set demos=2200 --set train=1000 --set val=200 --set test=1000`
  builds), e.g. --set dataset=<that file> --set nn.sas_temperature=0.05.
seed: 2024
args: {dataset: runs/cubes-1000.h5, epochs: 30, patience: 100, lr: 0.001, size: 64}
nodes:
  data:
    type: scene.LoadDataset
    params: {path: "${dataset}"}
  nn:
    type: learning.TrainNN
    inputs: {dataset: data.dataset}
    params: {epochs: "${epochs}", patience: "${patience}", lr: "${lr}", image_size: "${size}"}
  cll:
    type: learning.EvaluateCLL
    inputs: {model: nn.model, dataset: data.dataset}
outputs:
  cll: cll.table
