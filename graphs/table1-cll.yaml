cmpflow: 1
extends: datasets.yaml
name: table1-cll
doc: >-
  The paper's Table 1: conditional log-likelihood log p(w | c, t) of the test demonstrations'
  position-space RBF weights, for NN, CMP with z ~ N(0, I) and CMP with the learned prior, trained
  on each dataset of datasets.yaml (cubes = the paper's "sim", ycb = its "YCB"; 1000, 2000, 5000
  demonstrations) with early stopping on the validation CLL, and scored on the test split (as
  large as the training split) with S importance samples. The cubes_5000 dataset has the ids and
  params of deploy.yaml's / table2-ablation.yaml's, so it is built once for both.
seed: 2024
# The weight models' schedule: early stopping after `patience` epochs without a better validation
# CLL, the learning rate halved (lr_drop) after lr_patience flat epochs, and a cap (`epochs`) high
# enough that the early stopping ends every training, not the cap. Until issue 7's seventh session
# the cap was 60 (30 before the fifth): every CVAE's best epoch was then 57-60, the D=1000 models'
# validation CLL still rising by 0.005 nats/dim per epoch (0.59 at epoch 60, 0.80 at its best,
# epoch 146: docs/results.md). The LNs (trunks only) keep 40 epochs, patience 5.
args: {epochs: 300, ln_epochs: 40, patience: 15, ln_patience: 5, lr_drop: 0.5, lr_patience: 4,
       cll_samples: 100}
nodes:
  # ---- cubes_1000 ("D=1000 sim") ----
  cubes_1000_ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_1000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${ln_patience}"}
  cubes_1000_nn:
    type: learning.TrainNN
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_nn.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "NN"}
  cubes_1000_cmp_n01_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_cmp_n01.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I)"}
  cubes_1000_cmp_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_cmp.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior"}
  cubes_1000_cll:
    type: eval.MergeTables
    inputs: {a: cubes_1000_nn_cll.table, b: cubes_1000_cmp_n01_cll.table,
             c: cubes_1000_cmp_cll.table}
    params: {title: "CLL, cubes_1000"}
  # ---- cubes_2000 ("D=2000 sim") ----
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
  # ---- cubes_5000 ("D=5000 sim") ----
  cubes_5000_ln:
    type: learning.TrainLN
    inputs: {dataset: cubes_5000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${ln_patience}"}
  cubes_5000_nn:
    type: learning.TrainNN
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_nn.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "NN"}
  cubes_5000_cmp_n01_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_cmp_n01.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I)"}
  cubes_5000_cmp_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_cmp.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior"}
  cubes_5000_cll:
    type: eval.MergeTables
    inputs: {a: cubes_5000_nn_cll.table, b: cubes_5000_cmp_n01_cll.table,
             c: cubes_5000_cmp_cll.table}
    params: {title: "CLL, cubes_5000"}
  # ---- ycb_1000 ("D=1000 YCB") ----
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
  # ---- ycb_2000 ("D=2000 YCB") ----
  ycb_2000_ln:
    type: learning.TrainLN
    inputs: {dataset: ycb_2000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${ln_patience}"}
  ycb_2000_nn:
    type: learning.TrainNN
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_nn.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "NN"}
  ycb_2000_cmp_n01_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_cmp_n01.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I)"}
  ycb_2000_cmp_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_cmp.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior"}
  ycb_2000_cll:
    type: eval.MergeTables
    inputs: {a: ycb_2000_nn_cll.table, b: ycb_2000_cmp_n01_cll.table, c: ycb_2000_cmp_cll.table}
    params: {title: "CLL, ycb_2000"}
  # ---- ycb_5000 ("D=5000 YCB") ----
  ycb_5000_ln:
    type: learning.TrainLN
    inputs: {dataset: ycb_5000.dataset}
    params: {epochs: "${ln_epochs}", patience: "${ln_patience}"}
  ycb_5000_nn:
    type: learning.TrainNN
    inputs: {dataset: ycb_5000.dataset, trunk: ycb_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_5000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: ycb_5000.dataset, trunk: ycb_5000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_5000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: ycb_5000.dataset, trunk: ycb_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_5000_nn_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_5000_nn.model, dataset: ycb_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "NN"}
  ycb_5000_cmp_n01_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_5000_cmp_n01.model, dataset: ycb_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I)"}
  ycb_5000_cmp_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_5000_cmp.model, dataset: ycb_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior"}
  ycb_5000_cll:
    type: eval.MergeTables
    inputs: {a: ycb_5000_nn_cll.table, b: ycb_5000_cmp_n01_cll.table, c: ycb_5000_cmp_cll.table}
    params: {title: "CLL, ycb_5000"}
  # ---- Table 1: every (model, dataset) row ----
  table1:
    type: eval.MergeTables
    inputs: {a: cubes_1000_cll.table, b: ycb_1000_cll.table, c: cubes_2000_cll.table,
             d: ycb_2000_cll.table, e: cubes_5000_cll.table, f: ycb_5000_cll.table}
    params: {title: "CLL log p(w | c, t) of the test demonstrations, one row per model and dataset"}
  # ---- the paper's layout: one row per model, one column per dataset, the paper's beside ----
  table1_grid:
    type: eval.Pivot
    inputs: {table: table1.table}
    params:
      rows: model
      columns: dataset
      value: CLL per dim
      rename: "cubes-1000=D=1000 sim;ycb-1000=D=1000 YCB;cubes-2000=D=2000 sim;ycb-2000=D=2000 YCB;cubes-5000=D=5000 sim;ycb-5000=D=5000 YCB"
  table1_paper:
    type: eval.PaperComparison
    inputs: {table: table1_grid.table}
    params: {paper: table1, title: "Table 1: CLL per weight dimension (position weights), ours and the paper's"}
  report:
    type: eval.Report
    inputs: {table_1: table1_paper.table, table_2: table1.table}
    params:
      title: "cmpflow: Table 1, conditional log-likelihood"
      intro: >-
        CLL of the test split's position-space weights, nats per weight dimension (first table,
        the paper's beside ours) and per demonstration (second table), mean ± standard error.
      precision: 3
outputs:
  cubes_1000: ~
  cubes_2000: ~
  cubes_5000: ~
  ycb_1000: ~
  ycb_2000: ~
  ycb_5000: ~
  table1: table1_paper.table
  cll_rows: table1.table
  report: report.path
