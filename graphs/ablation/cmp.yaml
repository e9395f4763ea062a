# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../deploy.yaml
name: ablation-cmp
doc: >-
  Table 2, row "CMP": the full model exactly as graphs/deploy.yaml deploys it (CMP sample of
  force-space weights, localization-network goal, force-space MCS). Kept as its own file so that
  the four ablations are four files side by side.
