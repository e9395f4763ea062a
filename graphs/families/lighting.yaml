# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
extends: ../table2-ablation.yaml
name: table2-family-lighting
doc: >-
  A held-out scene family harder than the training distribution: the light's brightness and
  direction jittered by up to 30 % and each object's colour by up to 15 % (the datasets: 10 % and
  5 %), in the scene image and in the crops the yaw is read from. Table 2's four models as
  trained (the same cache entries), the same held-out scenes, only their pictures change.
nodes:
  render:  # the episodes' scene image
    params: {light_jitter: 0.3, colour_jitter: 0.15}
  look:  # the crops around the perceived target
    params: {light_jitter: 0.3, colour_jitter: 0.15}
