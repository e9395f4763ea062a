# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  Table 1's column "D=1000 YCB": NN, CMP with z ~ N(0, I) and CMP with the learned prior trained on
  the ycb_1000 dataset (after its localization network, whose trunk they start from), each scored
  by its test-split CLL, and the column's three rows.
include: [../datasets/ycb-1000.yaml, settings.yaml]
nodes:
  ycb_1000_ln:
    type: learning.TrainLN
    inputs: {dataset: ycb_1000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${ln_patience}"}
  ycb_1000_nn:
    type: learning.TrainNN
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_nn.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "NN"}
  ycb_1000_cmp_n01_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_cmp_n01.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I)"}
  ycb_1000_cmp_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_cmp.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior"}
  ycb_1000_cll:
    type: eval.MergeTables
    inputs: {a: ycb_1000_nn_cll.table, b: ycb_1000_cmp_n01_cll.table, c: ycb_1000_cmp_cll.table}
    params: {title: "CLL, ycb_1000"}
