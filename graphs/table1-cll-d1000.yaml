cmpflow: 1
extends: table1-cll.yaml
name: table1-cll-d1000
doc: >-
  The D=1000 columns of Table 1 only (cubes and ycb, 1000 training demonstrations): the six
  trainings of table1-cll.yaml that cost least, with its node ids and params, so a later run of
  the whole grid restores them from the cache.
remove: [cubes_2000_scenes, cubes_2000_render, cubes_2000_plan, cubes_2000_fit_position,
         cubes_2000_fit_force, cubes_2000, cubes_2000_nn, cubes_2000_cmp_n01, cubes_2000_cmp,
         cubes_2000_nn_cll, cubes_2000_cmp_n01_cll, cubes_2000_cmp_cll, cubes_2000_cll,
         cubes_5000_scenes, cubes_5000_render, cubes_5000_plan, cubes_5000_fit_position,
         cubes_5000_fit_force, cubes_5000, cubes_5000_nn, cubes_5000_cmp_n01, cubes_5000_cmp,
         cubes_5000_nn_cll, cubes_5000_cmp_n01_cll, cubes_5000_cmp_cll, cubes_5000_cll,
         ycb_2000_scenes, ycb_2000_render, ycb_2000_plan, ycb_2000_fit_position,
         ycb_2000_fit_force, ycb_2000, ycb_2000_nn, ycb_2000_cmp_n01, ycb_2000_cmp,
         ycb_2000_nn_cll, ycb_2000_cmp_n01_cll, ycb_2000_cmp_cll, ycb_2000_cll, ycb_5000_scenes,
         ycb_5000_render, ycb_5000_plan, ycb_5000_fit_position, ycb_5000_fit_force, ycb_5000,
         ycb_5000_nn, ycb_5000_cmp_n01, ycb_5000_cmp, ycb_5000_nn_cll, ycb_5000_cmp_n01_cll,
         ycb_5000_cmp_cll, ycb_5000_cll, cubes_2000_ln, cubes_5000_ln, ycb_2000_ln, ycb_5000_ln]
nodes:
  table1:
    inputs: {a: cubes_1000_cll.table, b: ycb_1000_cll.table, c: ~, d: ~, e: ~, f: ~}
outputs:
  cubes_2000: ~
  cubes_5000: ~
  ycb_2000: ~
  ycb_5000: ~
