#!/usr/bin/env bash
# Kill test: a run killed with SIGKILL at any moment leaves a cache that the next run can trust.
# Runs graphs/tiny-e2e.yaml once cleanly (the reference), then, for each of N kill points drawn
# from a printed seed over the reference's duration — data synthesis, training, episodes, cache
# writes — starts the graph from an empty cache, SIGKILLs it at that point, and checks that
#   - every entry in the cache is whole (meta.yaml present; the next run verifies every digest),
#   - the next run completes (restoring what the killed one kept), leaves no stale temporary in
#     the cache, and its outputs equal the reference's bit for bit (tools/same-outputs.sh).
#
#   kill_test.sh CMPFLOW_BINARY SOURCE_DIR [POINTS]     (CMPFLOW_KILL_SEED=S repeats a draw)
set -euo pipefail
cmpflow=$1; src=$2; points=${3:-20}
seed=${CMPFLOW_KILL_SEED:-$(( $(date +%s) % 100000 ))}
cap=${CMPFLOW_KILL_CAP_S:-420}   # seconds for the whole test
echo "kill test: seed $seed, $points points (CMPFLOW_KILL_SEED=$seed repeats it)"
work=$(mktemp -d /tmp/cmpflow-kill.XXXXXX)
keep=0
trap '[ $keep -eq 1 ] && echo "kept $work" || rm -rf "$work"' EXIT
run() { (cd "$src" && "$cmpflow" run graphs/tiny-e2e.yaml --threads 2 --quiet "$@"); }
now_ms() { date +%s%3N; }
# The entries of a cache (<cache>/<2 hex>/<key>) and its temporaries; nothing when it is absent.
entries_of() { [ -d "$1" ] && find "$1" -mindepth 2 -maxdepth 2 -type d ! -path "$1/tmp/*" || true; }
temps_of() { [ -d "$1/tmp" ] && find "$1/tmp" -mindepth 1 -maxdepth 1 || true; }

t0=$(now_ms)
run --out "$work/ref" --cache "$work/ref-cache" > "$work/ref.log" 2>&1 ||
  { cat "$work/ref.log"; echo "the reference run failed"; exit 1; }
duration=$(( $(now_ms) - t0 ))
echo "reference run: $duration ms"
# The kill points, in ms after the start: uniform over the reference run's duration.
mapfile -t at < <(awk -v s="$seed" -v n="$points" -v d="$duration" \
  'BEGIN { srand(s); for (i = 0; i < n; i++) printf "%d\n", 20 + rand() * d }')

failures=0; start=$(date +%s)
for i in "${!at[@]}"; do
  if [ $(( $(date +%s) - start )) -gt "$cap" ]; then
    echo "time cap of ${cap}s reached after $i points"; failures=$((failures + 1)); break
  fi
  cache="$work/cache"; rm -rf "$cache" "$work/killed" "$work/next"
  ms=${at[$i]}
  run --out "$work/killed" --cache "$cache" > "$work/killed.log" 2>&1 &
  pid=$!
  sleep "$(awk -v m="$ms" 'BEGIN { printf "%.3f", m / 1000 }')"
  # The shell running the graph execs nothing: kill cmpflow itself (the subshell's child).
  victim=$(pgrep -P "$pid" -x cmpflow || true)
  kill -KILL ${victim:-$pid} 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  entries=$(entries_of "$cache" | wc -l)
  temps=$(temps_of "$cache" | wc -l)
  running=$(grep -o '^\[[a-z0-9_-]*\]' "$work/killed/log.txt" 2>/dev/null | tail -1 || true)
  point="point $((i + 1)) at ${ms} ms (last log ${running:-none}; $entries entries, $temps temporaries)"
  partial=0
  for e in $(entries_of "$cache"); do
    [ -f "$e/meta.yaml" ] || { echo "$point: partial entry $e"; partial=1; }
  done
  if ! run --out "$work/next" --cache "$cache" > "$work/next.log" 2>&1; then
    echo "$point: the next run failed:"; tail -5 "$work/next.log"; failures=$((failures + 1)); continue
  fi
  left=$(temps_of "$cache" | wc -l)
  if [ "$left" -ne 0 ]; then echo "$point: $left stale temporaries after the next run"; partial=1; fi
  if ! cmp_out=$("$src/tools/same-outputs.sh" --subset "$work/ref" "$work/next" "point $((i + 1))"); then
    echo "$cmp_out"; partial=1
  fi
  if [ $partial -ne 0 ]; then
    failures=$((failures + 1)); keep=1
    mv "$work/killed" "$work/killed-$((i + 1))"; mv "$work/next" "$work/next-$((i + 1))"
    mv "$cache" "$work/cache-$((i + 1))"; cp "$work/next.log" "$work/next-$((i + 1)).log"
  else
    echo "$point: ok"
  fi
done
echo "kill test: $points points, $failures failed (seed $seed)"
[ $failures -eq 0 ]
