# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../table1-cll.yaml
name: probe-prior-seeds
doc: >-
  How much of Table 1's difference between the two priors is the training's seed? The D=1000 and
  D=2000 columns of table1-cll.yaml (its node ids and params, so their trainings are restored
  from the cache) and two more trainings of each CVAE per dataset, the same but for the node id,
  which is what a node's seed is derived from (..._s2, ..._s3). One table per dataset: the three
  trainings' test CLL for each prior; apps/cll_paired compares the priors over the trainings
  (docs/results.md, Table 1's discussion, quotes its run).
remove: [cubes_5000_scenes, cubes_5000_render, cubes_5000_plan, cubes_5000_fit_position,
         cubes_5000_fit_force, cubes_5000, ycb_5000_scenes, ycb_5000_render, ycb_5000_plan,
         ycb_5000_fit_position, ycb_5000_fit_force, ycb_5000, cubes_5000_ln, cubes_5000_nn,
         cubes_5000_cmp_n01, cubes_5000_cmp, cubes_5000_nn_cll, cubes_5000_cmp_n01_cll,
         cubes_5000_cmp_cll, cubes_5000_cll, ycb_5000_ln, ycb_5000_nn, ycb_5000_cmp_n01,
         ycb_5000_cmp, ycb_5000_nn_cll, ycb_5000_cmp_n01_cll, ycb_5000_cmp_cll, ycb_5000_cll]
nodes:
  table1:
    inputs: {a: cubes_1000_cll.table, b: ycb_1000_cll.table, c: cubes_2000_cll.table,
             d: ycb_2000_cll.table, e: ~, f: ~}
  cubes_1000_cmp_s2:
    type: learning.TrainCMP
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_cmp_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_cmp_s2.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s2)"}
  cubes_1000_cmp_n01_s2:
    type: learning.TrainCMP
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_cmp_n01_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_cmp_n01_s2.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s2)"}
  cubes_1000_cmp_s3:
    type: learning.TrainCMP
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_cmp_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_cmp_s3.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s3)"}
  cubes_1000_cmp_n01_s3:
    type: learning.TrainCMP
    inputs: {dataset: cubes_1000.dataset, trunk: cubes_1000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_1000_cmp_n01_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_1000_cmp_n01_s3.model, dataset: cubes_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s3)"}
  cubes_1000_seeds:
    type: eval.MergeTables
    inputs: {a: cubes_1000_cmp_cll.table, b: cubes_1000_cmp_s2_cll.table, c: cubes_1000_cmp_s3_cll.table,
             d: cubes_1000_cmp_n01_cll.table, e: cubes_1000_cmp_n01_s2_cll.table,
             f: cubes_1000_cmp_n01_s3_cll.table}
    params: {title: "CLL of three trainings per prior, cubes_1000"}
  ycb_1000_cmp_s2:
    type: learning.TrainCMP
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_cmp_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_cmp_s2.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s2)"}
  ycb_1000_cmp_n01_s2:
    type: learning.TrainCMP
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_cmp_n01_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_cmp_n01_s2.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s2)"}
  ycb_1000_cmp_s3:
    type: learning.TrainCMP
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_cmp_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_cmp_s3.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s3)"}
  ycb_1000_cmp_n01_s3:
    type: learning.TrainCMP
    inputs: {dataset: ycb_1000.dataset, trunk: ycb_1000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_1000_cmp_n01_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_1000_cmp_n01_s3.model, dataset: ycb_1000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s3)"}
  ycb_1000_seeds:
    type: eval.MergeTables
    inputs: {a: ycb_1000_cmp_cll.table, b: ycb_1000_cmp_s2_cll.table, c: ycb_1000_cmp_s3_cll.table,
             d: ycb_1000_cmp_n01_cll.table, e: ycb_1000_cmp_n01_s2_cll.table,
             f: ycb_1000_cmp_n01_s3_cll.table}
    params: {title: "CLL of three trainings per prior, ycb_1000"}
  cubes_2000_cmp_s2:
    type: learning.TrainCMP
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_cmp_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_cmp_s2.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s2)"}
  cubes_2000_cmp_n01_s2:
    type: learning.TrainCMP
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_cmp_n01_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_cmp_n01_s2.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s2)"}
  cubes_2000_cmp_s3:
    type: learning.TrainCMP
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_cmp_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_cmp_s3.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s3)"}
  cubes_2000_cmp_n01_s3:
    type: learning.TrainCMP
    inputs: {dataset: cubes_2000.dataset, trunk: cubes_2000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_2000_cmp_n01_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_2000_cmp_n01_s3.model, dataset: cubes_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s3)"}
  cubes_2000_seeds:
    type: eval.MergeTables
    inputs: {a: cubes_2000_cmp_cll.table, b: cubes_2000_cmp_s2_cll.table, c: cubes_2000_cmp_s3_cll.table,
             d: cubes_2000_cmp_n01_cll.table, e: cubes_2000_cmp_n01_s2_cll.table,
             f: cubes_2000_cmp_n01_s3_cll.table}
    params: {title: "CLL of three trainings per prior, cubes_2000"}
  ycb_2000_cmp_s2:
    type: learning.TrainCMP
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_cmp_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_cmp_s2.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s2)"}
  ycb_2000_cmp_n01_s2:
    type: learning.TrainCMP
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_cmp_n01_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_cmp_n01_s2.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s2)"}
  ycb_2000_cmp_s3:
    type: learning.TrainCMP
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_cmp_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_cmp_s3.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s3)"}
  ycb_2000_cmp_n01_s3:
    type: learning.TrainCMP
    inputs: {dataset: ycb_2000.dataset, trunk: ycb_2000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  ycb_2000_cmp_n01_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: ycb_2000_cmp_n01_s3.model, dataset: ycb_2000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s3)"}
  ycb_2000_seeds:
    type: eval.MergeTables
    inputs: {a: ycb_2000_cmp_cll.table, b: ycb_2000_cmp_s2_cll.table, c: ycb_2000_cmp_s3_cll.table,
             d: ycb_2000_cmp_n01_cll.table, e: ycb_2000_cmp_n01_s2_cll.table,
             f: ycb_2000_cmp_n01_s3_cll.table}
    params: {title: "CLL of three trainings per prior, ycb_2000"}
outputs:
  cubes_5000: ~
  ycb_5000: ~
  cubes_1000_seeds: cubes_1000_seeds.table
  ycb_1000_seeds: ycb_1000_seeds.table
  cubes_2000_seeds: cubes_2000_seeds.table
  ycb_2000_seeds: ycb_2000_seeds.table
