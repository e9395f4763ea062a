#!/usr/bin/env bash
# Table 1's trainings placed over 2 ranks against one process on both cores, alternated:
#   B: 1 rank x 2 threads (each training takes both cores, one after the other)
#   C: 2 ranks x 1 thread (cmpflow launch -n 2: trainings placed on the ranks by their recorded
#      times, longest first)
# graphs/table1-cll.yaml with its training schedule shortened by --set (EPOCHS, LN_EPOCHS): the
# placement is the graph's, the wall time a fraction of the full table's. A warm-up run builds the
# datasets into a shared cache and records every node's time (what C places by); every later run
# restores the datasets and retrains everything: each run gets its own `patience` and
# `ln_patience` (above the epoch caps, so they change nothing computed but the cache keys).
# Prints each run's wall time and the trainings' span, then the medians and the ratio.
#   tests/benchmarks/framework/dist_table1.sh BUILD_DIR [ROUNDS=1] [EPOCHS=3] [LN_EPOCHS=2]
set -euo pipefail
build=${1:?build dir}; rounds=${2:-1}; epochs=${3:-3}; ln_epochs=${4:-2}
src=$(cd "$(dirname "$0")/../../.." && pwd)
cmpflow=$build/bin/cmpflow
graph=$src/graphs/table1-cll.yaml
work=${KEEP_WORK:-$(mktemp -d)}; mkdir -p "$work"; [ -n "${KEEP_WORK:-}" ] || trap 'rm -rf "$work"' EXIT
cache=$work/cache
common=(--quiet --cache "$cache" --set "epochs=$epochs" --set "ln_epochs=$ln_epochs")
patience=100
run() {  # MODE NAME
  local mode=$1 name=$2 t0 t1
  patience=$((patience + 1))
  local sets=(--set "patience=$patience" --set "ln_patience=$patience")
  t0=$(date +%s.%N)
  case $mode in
    B) "$cmpflow" run "$graph" --threads 2 "${common[@]}" "${sets[@]}" --out "$work/$name" ;;
    C) "$cmpflow" launch -n 2 -- run "$graph" --threads 1 "${common[@]}" "${sets[@]}" \
         --out "$work/$name" ;;
  esac >"$work/$name.log" 2>&1 || { echo "$name failed: see $work/$name.log"; tail -5 "$work/$name.log"; exit 1; }
  t1=$(date +%s.%N)
  echo "$mode $(python3 -c "print(f'{$t1 - $t0:.1f}')")" >>"$work/times"
  echo "$name: $(tail -1 "$work/times")"
}
echo "machine: $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); epochs $epochs, ln_epochs $ln_epochs"
run B warmup
: >"$work/times"
for r in $(seq "$rounds"); do run B "B-$r"; run C "C-$r"; done
python3 - "$work/times" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1])]
med = {m: st.median(float(r[1]) for r in rows if r[0] == m) for m in "BC"}
print(f"median 1 rank x 2 threads {med['B']:.1f} s, 2 ranks x 1 thread {med['C']:.1f} s: "
      f"2 ranks {med['B'] / med['C']:.2f}x")
PY
