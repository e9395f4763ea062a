#!/usr/bin/env bash
# Data-parallel training (issue 21) of the Table 2 CMP network — 96 px, 32 channels, batch 64, a
# frozen trunk from an LN as in Table 2 — for one epoch of DEMOS synthetic demonstrations
# (build/bin/train_steps), three ways on one machine:
#   A  2 ranks x 1 thread, data-parallel: cmpflow launch -n 2 -- train_steps ... --data-parallel
#   B  1 rank x 1 thread (the one-process loop)
#   C  1 rank x 2 threads (the one-process loop)
# alternated A B C, ROUNDS times; per case the medians of: demos/s of the steps, demos/s of setup
# (the frozen trunk's features of the split, computed whole on every rank) + steps, and for A the
# all-reduce's share of a step (TrainReport::phases.all_reduce over the steps' time; waiting for
# the other rank included) and its ms per step, from rank 0's line.
#   tests/benchmarks/learning/dp_train.sh [BUILD_DIR] [ROUNDS] [DEMOS]   (default: build 3 1536)
set -euo pipefail
build=${1:-build}
rounds=${2:-3}
demos=${3:-1536}
bin="$build/bin/train_steps"
cmpflow="$build/bin/cmpflow"
for b in "$bin" "$cmpflow"; do
  [ -x "$b" ] || { echo "dp_train: $b not built (cmake --build $build)" >&2; exit 1; }
done
common=(cmp --trunk --size 96 --train "$demos" --val 128 --epochs 1)
field() { sed -n "s/.*\"$1\": \([0-9.e+-]*\).*/\1/p" | head -n 1; }
median() { sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }
# The figures of one JSON line: steps rate, setup + steps rate, all-reduce share (%), ms per step.
figures() {
  python3 -c '
import json, sys
r = json.loads(sys.stdin.read())
p = r["phases"]
steps = p["data"] + p["forward"] + p["backward"] + p["all_reduce"] + p["optimizer"]
print(r["examples"] / steps, r["demos_per_s"], 100 * p["all_reduce"] / steps,
      1e3 * p["all_reduce"] / r["steps"], 1e3 * steps / r["steps"], p["setup"])'
}
declare -A rows
echo "machine: $(nproc) cores, $(uptime | sed 's/.*load/load/')"
for ((i = 0; i < rounds; i++)); do
  for case in A B C; do
    case $case in
    A) line=$(OPENBLAS_NUM_THREADS=1 "$cmpflow" launch -n 2 -- "$bin" "${common[@]}" --threads 1 \
         --data-parallel | grep '"rank": 0') ;;
    B) line=$(OPENBLAS_NUM_THREADS=1 "$bin" "${common[@]}" --threads 1) ;;
    C) line=$(OPENBLAS_NUM_THREADS=2 "$bin" "${common[@]}" --threads 2) ;;
    esac
    f=$(figures <<<"$line")
    echo "round $((i + 1)) $case: steps demos/s, setup+steps demos/s, all-reduce %, ms, step ms, setup s: $f"
    rows[$case]+="$f"$'\n'
  done
done
col() { printf '%s' "${rows[$1]}" | awk -v c="$2" 'NF {print $c}' | median; }
echo
printf '%-32s %14s %20s %14s %14s %12s\n' case "steps demos/s" "setup+steps demos/s" \
  "all-reduce %" "all-reduce ms" "step ms"
for case in A B C; do
  name=$([ $case = A ] && echo "A: 2 ranks x 1 thread, DP" || { [ $case = B ] && echo "B: 1 rank x 1 thread" || echo "C: 1 rank x 2 threads"; })
  printf '%-32s %14.1f %20.1f %14.1f %14.2f %12.1f\n' "$name" "$(col $case 1)" "$(col $case 2)" \
    "$(col $case 3)" "$(col $case 4)" "$(col $case 5)"
done
