#!/usr/bin/env python3
"""Where a training's time goes, per torch op: sums the top-level CPU ops of a Chrome trace written
by `train_steps ... --profile FILE` (torch's legacy profiler) and prints the largest, with their
share of the traced time and milliseconds per optimiser step.
  profile_ops.py TRACE.json STEPS [--top 15]
"""
import argparse
import collections
import json

p = argparse.ArgumentParser()
p.add_argument("trace")
p.add_argument("steps", type=int)
p.add_argument("--top", type=int, default=15)
a = p.parse_args()
events = [e for e in json.load(open(a.trace)) if e.get("ph") == "X"]
# Top level only: an op that runs inside another op's interval on the same thread is its child.
events.sort(key=lambda e: (e.get("tid", 0), e["ts"], -e["dur"]))
total = collections.Counter()
end = {}
for e in events:
    tid = e.get("tid", 0)
    if e["ts"] < end.get(tid, -1):
        continue
    end[tid] = e["ts"] + e["dur"]
    total[e["name"]] += e["dur"]
traced = sum(total.values())
print(f"{'op':45} {'share':>7} {'ms/step':>9}")
for name, us in total.most_common(a.top):
    print(f"{name[:45]:45} {100 * us / traced:6.1f}% {us / 1000 / a.steps:9.2f}")
print(f"{'(all top-level ops)':45} {100.0:6.1f}% {traced / 1000 / a.steps:9.2f}")
