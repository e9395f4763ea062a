# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../deploy.yaml
include: [../rows/best-of-s.yaml]
name: probe-best-of-s
doc: >-
  Where "CMP, best of S" takes its settings: CMP and CMP, best of S (graphs/rows/best-of-s.yaml)
  on the **validation** scenes (first_scene 1000000), paired by episode; the models are
  deploy.yaml's (the same cache entries as Table 2's). Run it for each candidate setting, e.g.
  `--set alternatives=3` (S = 4), 7, 15 and `--set choose_enough=0.01` ... 0.03, and for YCB with
  `--set objects=ycb --set gap=0.035 --set margin=0.05`; docs/results.md records the choice.
args: {first_scene: 1000000}
nodes:
  rows:
    type: eval.MergeTables
    inputs: {a: cmp_outcomes.table, b: best_outcomes.table}
    params: {title: "CMP and CMP, best of S, on the validation scenes"}
  comparison:
    inputs: {table: rows.table}
  report:
    inputs: {table_2: best_paired.table}
    params:
      title: "cmpflow: CMP, best of S, on the validation scenes"
outputs:
  paired: best_paired.table
