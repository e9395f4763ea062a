#!/usr/bin/env python3
"""The equivalence check of a change that keeps the maths (data path, layout, threads): the first
N steps' losses of two train_steps runs (two builds, or two options) agree to a relative
tolerance. Prints the largest relative difference; exit 1 when it exceeds the tolerance.
  compare_losses.py OLD.json NEW.json [--steps 50] [--rtol 1e-5]
"""
import argparse
import json
import sys

p = argparse.ArgumentParser()
p.add_argument("old")
p.add_argument("new")
p.add_argument("--steps", type=int, default=50)
p.add_argument("--rtol", type=float, default=1e-5)
a = p.parse_args()
old = json.load(open(a.old))["losses"][: a.steps]
new = json.load(open(a.new))["losses"][: a.steps]
if len(old) < a.steps or len(new) < a.steps:
    sys.exit(f"compare_losses: need {a.steps} steps, have {len(old)} and {len(new)}")
worst = max(range(a.steps), key=lambda i: abs(new[i] - old[i]) / abs(old[i]))
rel = abs(new[worst] - old[worst]) / abs(old[worst])
print(f"{a.steps} steps: largest relative difference {rel:.2e} at step {worst + 1} "
      f"({old[worst]!r} vs {new[worst]!r}); tolerance {a.rtol:g}")
sys.exit(0 if rel <= a.rtol else 1)
