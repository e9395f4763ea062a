# yaml-language-server: $schema=../../schemas/graph.schema.json
cmpflow: 1
doc: >-
  The row "CMP, best of S" (beyond the paper; docs/baxter.md, "Choosing among samples"): the
  deployed CMP of deploy.yaml draws S = 1 + `alternatives` weight vectors per episode — its own
  draw (cmp_sample, the one the row "CMP" executes) and `alternatives` more — and the actor runs
  the one whose predicted approach keeps the open fingers clearest of the *perceived* neighbours
  within the arm's reach (counted up to `choose_enough` m; of the draws that keep it, the first).
  Same LN goal, same perception, same episodes as CMP: the two rows are paired by episode
  (best_paired, McNemar's test). Included by table2-ablation.yaml and graphs/probes/best-of-s.yaml
  (where S was chosen, on the validation scenes: S = 4, docs/results.md).
args: {alternatives: 3, choose_enough: 0.02}
nodes:
  best_draws:  # the further draws (their own node: their own seed per episode)
    type: sampling.DrawWeights
    inputs: {image: render.image, task: scenes.task, model: cubes_5000_cmp_force.model}
    params: {samples: "${alternatives}"}
  best_alternatives:
    type: sampling.MakePolicies
    inputs: {weights: best_draws.draws, goal: cmp_localize.goal}
  best_execute:  # CMP's own policy (cmp_policy) or one of the alternatives
    type: baxter.ExecutePolicy
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             policy: cmp_policy.policy, alternatives: best_alternatives.policies,
             goal: cmp_localize.goal}
    params: {label: "CMP, best of S", render: true, pregrasp_height: "${pregrasp_height}",
             descent_retries: "${descent_retries}", align_yaw: "${align_yaw}",
             yaw_clearance: "${yaw_clearance}", choose: clearance,
             choose_enough: "${choose_enough}"}
  best_outcomes:
    type: eval.OutcomeTable
    inputs: {outcome: best_execute.outcome}
    params: {label: "CMP, best of S", title: "Outcomes on held-out scenes, simulated Baxter"}
  best_paired:  # CMP and CMP, best of S on the same episodes
    type: eval.PairedOutcomes
    inputs: {a: cmp_execute.outcome, b: best_execute.outcome}
    params: {title: "CMP against CMP, best of S, paired by episode"}
