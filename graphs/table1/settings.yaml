# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: The training schedule and scoring of every Table 1 column (override them with --set).
# epochs: the weight models' epoch cap (high enough that the early stopping ends every training);
# patience: epochs without a better validation CLL before a weight model stops; lr_drop,
# lr_patience: the learning rate is multiplied by lr_drop after lr_patience flat epochs;
# ln_epochs, ln_patience: the localization networks' (trunks only) cap and patience;
# cll_samples: importance samples S of the test CLL. docs/results.md says how each was chosen.
args: {epochs: 300, ln_epochs: 40, patience: 15, ln_patience: 5, lr_drop: 0.5, lr_patience: 4,
       cll_samples: 100}
