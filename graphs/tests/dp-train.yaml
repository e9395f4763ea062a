# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
include: [../datasets/cubes-5000.yaml]
name: dp-train
doc: >-
  Data-parallel training at toy size, for tests/dist/dp_cases.sh: the cube dataset with 43
  demonstrations of 32 x 32 px (27 to train on, so that the last batch of 8 is 3 and the shards
  of 2 ranks are uneven), then a CMP, an NN and an LN trained with data_parallel: true for two
  epochs. Run on 1 rank and on 2 (cmpflow launch -n 2), the models must agree within the
  tolerance docs/learning.md states.
seed: 2024
args: {image_size: 32, samples: 40, epochs: 2}
nodes:
  cubes_5000_scenes:
    params: {count: 43}
  cubes_5000:
    params: {train: 27, val: 8, test: 8, name: cubes-27}
  dp_cmp:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset}
    params: {space: position, data_parallel: true, epochs: "${epochs}", patience: 5,
             image_size: 32, channels: 8, hidden: 32, latent: 4, batch: 8, val_samples: 2,
             gsnn_weight: 0.5}
  dp_nn:
    type: learning.TrainNN
    inputs: {dataset: cubes_5000.dataset}
    params: {space: position, data_parallel: true, epochs: "${epochs}", patience: 5,
             image_size: 32, channels: 8, hidden: 32, batch: 8}
  dp_ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_5000.dataset}
    params: {data_parallel: true, epochs: "${epochs}", patience: 5, image_size: 32, channels: 8,
             batch: 8}
outputs:
  cmp: dp_cmp.model
  nn: dp_nn.model
  ln: dp_ln.model
