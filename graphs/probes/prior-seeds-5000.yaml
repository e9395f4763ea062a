# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../table1-cll.yaml
name: probe-prior-seeds-5000
doc: >-
  The D=5000 sim column of prior-seeds.yaml's question: table1-cll.yaml whole (its stages restore
  from the cache) and two more trainings of each CVAE on cubes_5000, the same but for the node id
  (hence the seed); one table of the three trainings per prior, as prior-seeds.yaml has. Compare
  with apps/cll_paired over the three trainings (docs/results.md).
nodes:
  cubes_5000_cmp_s2:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_cmp_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_cmp_s2.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s2)"}
  cubes_5000_cmp_n01_s2:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_cmp_n01_s2_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_cmp_n01_s2.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s2)"}
  cubes_5000_cmp_s3:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_cmp_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_cmp_s3.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, learned prior (s3)"}
  cubes_5000_cmp_n01_s3:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             lr_drop: "${lr_drop}", lr_patience: "${lr_patience}"}
  cubes_5000_cmp_n01_s3_cll:
    type: learning.EvaluateCLL
    inputs: {model: cubes_5000_cmp_n01_s3.model, dataset: cubes_5000.dataset}
    params: {split: test, samples: "${cll_samples}", label: "CMP, z ~ N(0, I) (s3)"}
  cubes_5000_seeds:
    type: eval.MergeTables
    inputs: {a: cubes_5000_cmp_cll.table, b: cubes_5000_cmp_s2_cll.table,
             c: cubes_5000_cmp_s3_cll.table, d: cubes_5000_cmp_n01_cll.table,
             e: cubes_5000_cmp_n01_s2_cll.table, f: cubes_5000_cmp_n01_s3_cll.table}
    params: {title: "CLL of three trainings per prior, cubes_5000"}
outputs:
  cubes_5000_seeds: cubes_5000_seeds.table
