#!/usr/bin/env bash
# The 5,000-demonstration dataset (graphs/benchmarks/dataset-5000.yaml) from scratch in three
# ways, alternated round by round so that they share the machine's moods:
#   A: 1 rank x 1 thread     B: 1 rank x 2 threads     C: 2 ranks x 1 thread (cmpflow launch)
# Each run: --no-cache, --trace. Prints per run the whole graph's wall time and the synthesis
# stages' span (first task start to the last tick of the scene, render, plan and fit nodes, from
# the merged trace), then the medians and the ratios; checks that the three datasets are
# byte-identical.
#   tests/benchmarks/framework/dist_dataset.sh BUILD_DIR [ROUNDS=3]
# With KEEP_WORK=DIR the runs (outputs, traces, logs) are kept in DIR for a look afterwards.
set -euo pipefail
build=${1:?build dir}; rounds=${2:-3}
src=$(cd "$(dirname "$0")/../../.." && pwd)
cmpflow=$build/bin/cmpflow
graph=$src/graphs/benchmarks/dataset-5000.yaml
work=${KEEP_WORK:-$(mktemp -d)}; mkdir -p "$work"; [ -n "${KEEP_WORK:-}" ] || trap 'rm -rf "$work"' EXIT
span() {  # the synthesis stages' span in seconds, from a trace
  python3 - "$1" <<'PY'
import json, sys
ev = [e for e in json.load(open(sys.argv[1]))["traceEvents"] if e.get("ph") == "X"]
t0 = min(e["ts"] for e in ev)
stages = ("_scenes", "_render", "_plan", "_fit_position", "_fit_force")
end = max(e["ts"] + e["dur"] for e in ev
          if e["cat"] == "tick" and e["name"].split(" #")[0].endswith(stages))
print(f"{(end - t0) / 1e6:.2f}")
PY
}
run() {  # MODE ROUND
  local mode=$1 r=$2 out=$work/$1-$2 t0 t1
  t0=$(date +%s.%N)
  case $mode in
    A) "$cmpflow" run "$graph" --threads 1 --no-cache --quiet --out "$out" --trace "$out.json" ;;
    B) "$cmpflow" run "$graph" --threads 2 --no-cache --quiet --out "$out" --trace "$out.json" ;;
    C) "$cmpflow" launch -n 2 -- run "$graph" --threads 1 --no-cache --quiet --out "$out" \
         --trace "$out.json" ;;
  esac >"$out.log" 2>&1
  t1=$(date +%s.%N)
  echo "$mode $(python3 -c "print(f'{$t1 - $t0:.2f}')") $(span "$out.json")" >>"$work/times"
  tail -1 "$work/times"
}
echo "mode whole_s synthesis_s   (machine: $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg))"
for r in $(seq "$rounds"); do for m in A B C; do run $m "$r"; done; done
python3 - "$work/times" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1])]
med = {m: (st.median(float(r[1]) for r in rows if r[0] == m),
           st.median(float(r[2]) for r in rows if r[0] == m)) for m in "ABC"}
names = {"A": "1 rank x 1 thread", "B": "1 rank x 2 threads", "C": "2 ranks x 1 thread"}
for m in "ABC":
    print(f"median {names[m]:20s} whole {med[m][0]:7.2f} s  synthesis {med[m][1]:7.2f} s")
print(f"2 ranks against 1 x 1: synthesis {med['A'][1] / med['C'][1]:.2f}x, whole {med['A'][0] / med['C'][0]:.2f}x")
print(f"2 ranks against 1 x 2: synthesis {med['B'][1] / med['C'][1]:.2f}x, whole {med['B'][0] / med['C'][0]:.2f}x")
# Paired by round (A, B and C of one round share the machine's mood): each round's ratios, and
# their median, which a drift between rounds does not bias the way medians per mode can.
by_round = [{r[0]: float(r[2]) for r in rows[i:i + 3]} for i in range(0, len(rows) - 2, 3)]
pa = [r["A"] / r["C"] for r in by_round]
pb = [r["B"] / r["C"] for r in by_round]
print("per round, synthesis: C against A " + " ".join(f"{x:.2f}x" for x in pa) +
      f" (median {st.median(pa):.2f}x); C against B " + " ".join(f"{x:.2f}x" for x in pb) +
      f" (median {st.median(pb):.2f}x)")
PY
ref=$(find "$work/A-1" -name '*.h5' | head -1)
for d in "$work"/[ABC]-*/; do
  f=$(find "$d" -name '*.h5' | head -1)
  cmp -s "$ref" "$f" || { echo "DIFFERENT dataset: $f"; exit 1; }
done
echo "every dataset byte-identical to 1 rank x 1 thread's"
