# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
name: python-models
doc: >-
  The models of the Python package's model tests (tests/python/test_models.py): tests/python's
  ten-demonstration 32 x 32 px cubes dataset and, trained for one epoch at toy size, one network
  of every config the stock graphs use -- CMP with a learned prior on an LN's trunk, CMP with
  z ~ N(0, I) and without the spatial soft-argmax, NN, LN, the grasp perception -- plus a CMP with late task fusion and
  one at a 16-px input (its images resized from the dataset's 32 px).
seed: 22
include: [../../graphs/datasets/cubes-5000.yaml]
args: {image_size: 32, samples: 30}
nodes:
  cubes_5000_scenes:
    params: {count: 10}
  cubes_5000:
    params: {train: 6, val: 2, test: 2, name: python-models}
  ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 32, channels: 4, batch: 4}
  cmp:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: ln.model}
    params: {epochs: 1, image_size: 32, channels: 4, hidden: 8, latent: 3, batch: 4, val_samples: 2}
  cmp_n01_nosas:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 32, channels: 4, hidden: 8, latent: 3, batch: 4, val_samples: 2,
             prior: standard_normal, spatial_softmax: false}
  cmp_late:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 32, channels: 4, hidden: 8, latent: 3, batch: 4, val_samples: 2,
             task_fusion: late}
  cmp_16:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 16, channels: 4, hidden: 8, latent: 3, batch: 4, val_samples: 2}
  nn:
    type: learning.TrainNN
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 32, channels: 4, hidden: 8, batch: 4}
  perception:
    type: learning.TrainPerception
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 32, channels: 4, batch: 4}
outputs:
  dataset: cubes_5000.dataset
  perception: perception.model
  cmp: cmp.model
  cmp_n01_nosas: cmp_n01_nosas.model
  cmp_late: cmp_late.model
  cmp_16: cmp_16.model
  nn: nn.model
  ln: ln.model
