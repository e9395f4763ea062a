# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
name: table1-cll-d1000
doc: >-
  The D=1000 columns of Table 1 only (cubes and ycb, 1000 training demonstrations): the six
  trainings of table1-cll.yaml that cost least, with its node ids and params, so a later run of
  the whole grid restores them from the cache.
seed: 2024
include: [datasets/cubes-1000.yaml, datasets/ycb-1000.yaml, table1/cubes-1000.yaml,
          table1/ycb-1000.yaml, table1/report.yaml]
nodes:
  table1:
    inputs: {a: cubes_1000_cll.table, b: ycb_1000_cll.table, c: ~, d: ~, e: ~, f: ~}
# The datasets are intermediate results here, not outputs.
outputs:
  cubes_1000: ~
  ycb_1000: ~
