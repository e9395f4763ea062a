cmpflow: 1
name: python-fixture
doc: >-
  The fixture of the Python package's tests (tests/python): a ten-demonstration cubes dataset of
  32 x 32 px images and 30 phase samples (graphs/datasets/cubes-5000.yaml at toy size), and
  primitives.Reconstruct of its position-space weights, whose cached output the tests compare
  cmpflow.primitives with; a tiny NN trained for one epoch and its CLL on the test split, for the
  tables a run directory holds (training curves, CLL per demonstration).
seed: 22
include: [../../graphs/datasets/cubes-5000.yaml]
args: {image_size: 32, samples: 30}
nodes:
  cubes_5000_scenes:
    params: {count: 10}
  cubes_5000:
    params: {train: 6, val: 2, test: 2, name: python-fixture}
  reconstruct:
    type: primitives.Reconstruct
    inputs: {weights: cubes_5000_fit_position.weights}
    params: {samples: 30, duration: 2.0}
  nn:
    type: learning.TrainNN
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: 1, image_size: 32, channels: 4, hidden: 8, batch: 4}
  nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: nn.model, dataset: cubes_5000.dataset}
    params: {split: test, label: "NN (fixture)"}
outputs:
  dataset: cubes_5000.dataset
  reconstructed: reconstruct.trajectory
  cll: nn_cll.table
