# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  Table 1's tables and report: every (model, dataset) row, the paper's layout (one row per model,
  one column per dataset) beside the paper's numbers, and the report. `table1` merges the six
  columns' rows (a..f); a graph with fewer columns unwires the others.
nodes:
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
  table1: table1_paper.table
  cll_rows: table1.table
  report: report.path
