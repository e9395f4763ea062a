# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  Table 1's column "D=2000 sim": NN, CMP with z ~ N(0, I) and CMP with the learned prior trained on
  the cubes_2000 dataset (after its localization network, whose trunk they start from), each scored
  by its test-split CLL, and the column's three rows.
include: [../datasets/cubes-2000.yaml, settings.yaml]
nodes:
  cubes_2000_ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_2000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${ln_patience}"}
  cubes_2000_nn:
    type: learning.TrainNN
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_nn.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "NN"}
  cubes_2000_cmp_n01_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_cmp_n01.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I)"}
  cubes_2000_cmp_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_cmp.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior"}
  cubes_2000_cll:
    type: eval.MergeTables
    inputs: {a: cubes_2000_nn_cll.table, b: cubes_2000_cmp_n01_cll.table,
             c: cubes_2000_cmp_cll.table}
    params: {title: "CLL, cubes_2000"}
