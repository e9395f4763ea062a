# yaml-language-server: $schema=../schemas/graph.schema.json
cmpflow: 1
extends: table2-ablation.yaml
name: tiny-e2e
doc: >-
  The whole pipeline at toy size, for CI (tests/pipeline): table2-ablation.yaml (which extends
  deploy.yaml, which includes datasets/cubes-5000.yaml) with 40 demonstrations of 32 x 32 px
  instead of 5000,
  tiny networks trained for one epoch, three held-out episodes per model, plus Table 1's three
  CLL rows for this dataset and the trajectory figure. The numbers mean nothing; the wiring,
  the tables' rows and columns, the report and the cache are what it checks.
args: {demos: 40, train: 24, val: 8, test: 8, image_size: 32, samples: 40, episodes: 3, tries: 1,
       epochs: 1, ln_epochs: 1, patience: 1, cll_samples: 4}
nodes:
  cubes_5000_cmp_force:
    params: {image_size: 32, channels: 8, hidden: 32, latent: 4, batch: 8, val_samples: 2}
  cubes_5000_ln:
    params: {image_size: 32, channels: 8, batch: 8}
  cubes_5000_nn:
    params: {image_size: 32, channels: 8, hidden: 32, batch: 8}
  cubes_5000_cmp_nosas:
    params: {image_size: 32, channels: 8, hidden: 32, latent: 4, batch: 8, val_samples: 2}
  cubes_5000_cmp_gsnn:
    params: {image_size: 32, channels: 8, hidden: 32, latent: 4, batch: 8, val_samples: 2}
  # ---- Table 1's rows for this dataset (as in table1-cll.yaml) ----
  cubes_5000_cmp:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, epochs: "${epochs}", patience: "${patience}",
             image_size: 32, channels: 8, hidden: 32, latent: 4, batch: 8, val_samples: 2}
  cubes_5000_cmp_n01:
    type: learning.TrainCMP
    inputs: {dataset: cubes_5000.dataset, trunk: cubes_5000_ln.model}
    params: {space: position, prior: standard_normal, epochs: "${epochs}", patience: "${patience}",
             image_size: 32, channels: 8, hidden: 32, latent: 4, batch: 8, val_samples: 2}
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
  cll:
    type: eval.MergeTables
    inputs: {a: cubes_5000_nn_cll.table, b: cubes_5000_cmp_n01_cll.table,
             c: cubes_5000_cmp_cll.table}
    params: {title: "CLL of the test demonstrations (position weights)"}
  cmp_integrate:
    type: primitives.Integrate
    inputs: {weights: cmp_sample.weights, goal: cmp_localize.goal}
    params: {start: [0.40, 0.30, 0.145]}
  trajectories:
    type: eval.TrajectoryFigure
    inputs: {image: render.image, a: nn_reconstruct.trajectory, b: noln_reconstruct.trajectory,
             c: cmp_integrate.trajectory, goal: cmp_localize.goal}
    params: {labels: "NN,CMP - LN,CMP", max_images: 3, columns: 3}
  report:
    inputs: {table_2: cll.table, figure_2: trajectories.png}
    params:
      title: "cmpflow: tiny end-to-end run"
      intro: >-
        40 demonstrations of 32 x 32 px, every network trained for one epoch, three held-out
        episodes per model: a test of the wiring, the tables and the report, not a result.
      captions: "Verdicts (%), ours beside the paper's;Trajectories over the held-out scenes: NN, CMP − LN, CMP (its localization goal marked);CMP training curves;Localization network training curves;NN: the first episode of each verdict;CMP − LN: the first episode of each verdict"
outputs:
  cll: cll.table
