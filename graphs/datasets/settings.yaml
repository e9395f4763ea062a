# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: The settings every dataset of graphs/datasets/ reads (override them with --set).
# image_size: rendered image width and height (px); samples: phase samples per trajectory;
# kernels: RBF kernels per dimension; noise: the planner's path noise (m); planner: rrtconnect or
# prm; time_law: how the planned path is timed before fitting (min_jerk: rest to rest);
# reference: what the force-space weights are fitted against (min_jerk: a minimum-jerk line from
# start to goal; none: the paper's eq. 4 as written); ycb_gap, ycb_margin: the least gap between
# ycb objects and the planner's keep-out margin around each (m); ycb_iterations: the planner's
# budget for ycb scenes. docs/scene.md and docs/primitives.md say why each value.
args: {image_size: 128, samples: 100, kernels: 15, noise: 0.01, planner: rrtconnect,
       time_law: min_jerk, reference: min_jerk, ycb_gap: 0.035, ycb_margin: 0.05,
       ycb_iterations: 200000}
