#!/usr/bin/env bash
# The executor's dispatch cost against tbb::flow, alternated: N rounds (default 5), each running
# every benchmark of both once (cmpflow's chain and fan-out with its run directory and in memory,
# TBB's chain and fan-out, 1 and 2 threads, and 16 x 10 ms nodes), then the median per-node cost
# of each over the rounds and the ratios the issue asks for. With OLD_BUILD_DIR, each round runs
# that build's benchmark too (old, then new), and the old build's medians are printed first: a
# before/after on a shared, noisy machine.
#   tests/benchmarks/framework/dispatch_vs_tbb.sh [BUILD_DIR] [ROUNDS] [OLD_BUILD_DIR]
set -euo pipefail
build=${1:-build}
rounds=${2:-5}
old=${3:-}
out=$(mktemp -d /tmp/cmpflow-dispatch.XXXXXX)
sides=(new)
[ -n "$old" ] && sides=(old new)
for r in $(seq 1 "$rounds"); do
  for side in "${sides[@]}"; do
    b=$build; [ "$side" = old ] && b=$old
    mkdir -p "$out/$side"
    "$b/bin/bench_framework" --benchmark_filter='Chain|FanOut|Parallel16' \
      --benchmark_min_time=0.5 --benchmark_format=csv 2>/dev/null > "$out/$side/round-$r.csv"
  done
done
for side in "${sides[@]}"; do
[ ${#sides[@]} -gt 1 ] && echo "== $side build ($([ "$side" = old ] && echo "$old" || echo "$build"))"
python3 - "$out/$side" "$rounds" <<'PY'
import csv, statistics, sys, glob
out, rounds = sys.argv[1], int(sys.argv[2])
values = {}
for f in sorted(glob.glob(out + "/round-*.csv")):
    lines = [l for l in open(f) if l.startswith('"BM_') or l.startswith('name,')]
    for row in csv.DictReader(lines):
        name = row["name"].replace("/real_time", "")
        per = row.get("per_node") or ""
        v = float(per) * 1e6 if per else float(row["real_time"])  # µs per node, or ms
        values.setdefault(name, []).append(v)
med = {k: statistics.median(v) for k, v in values.items()}
print(f"median of {rounds} alternated rounds (µs per node; Parallel16 in ms)")
for k in sorted(med):
    print(f"  {k:28s} {med[k]:9.3f}   ({', '.join(f'{x:.3f}' for x in values[k])})")
def ratio(a, b):
    return med[a] / med[b] if a in med and b in med else float("nan")
print("ratios")
for t in (1, 2):
    print(f"  chain, {t} thread(s): cmpflow with run dir / TBB = {ratio(f'BM_Chain/{t}', f'BM_TbbChain/{t}'):.2f}; in memory / TBB = {ratio(f'BM_ChainInMemory/{t}', f'BM_TbbChain/{t}'):.2f}")
    print(f"  fan-out, {t} thread(s): cmpflow with run dir / TBB = {ratio(f'BM_FanOut/{t}', f'BM_TbbFanOut/{t}'):.2f}; in memory / TBB = {ratio(f'BM_FanOutInMemory/{t}', f'BM_TbbFanOut/{t}'):.2f}")
print(f"  fan-out per node, 2 threads / 1 thread: with run dir {ratio('BM_FanOut/2', 'BM_FanOut/1'):.2f}, in memory {ratio('BM_FanOutInMemory/2', 'BM_FanOutInMemory/1'):.2f}")
print(f"  16 x 10 ms nodes, speed-up on 2 threads: {ratio('BM_Parallel16/1', 'BM_Parallel16/2'):.2f}x")
PY
done
rm -rf "$out"
