#!/usr/bin/env bash
# A restructuring changes no result: runs graphs with two builds of cmpflow (same seed, same
# --threads, each from an empty cache) and compares every file the runs wrote, byte for byte —
# tables, datasets, models, verdicts, pictures — except the run's own bookkeeping (manifest.yaml,
# log.txt, timings.csv) and a CSV's `seconds` column: tools/same-outputs.sh does the comparing.
#
#   tools/identity-check.sh OLD_BUILD_DIR NEW_BUILD_DIR [GRAPH...]   (default: demo, tiny-e2e)
#
# CMPFLOW_IDENTITY_RUNS=DIR compares the runs kept in DIR (by an earlier call) without running.
# Each build is run from its own source tree (the build's CMakeCache names it), so graphs,
# object sets and URDF are that checkout's. Exit 0 when every file is identical.
set -euo pipefail
[ $# -ge 2 ] || { sed -n 2,9p "$0" >&2; exit 2; }
old=$(cd "$1" && pwd); new=$(cd "$2" && pwd); shift 2
graphs=("$@"); [ ${#graphs[@]} -gt 0 ] || graphs=(tiny-e2e demo)
threads=${CMPFLOW_THREADS:-2}
work=${CMPFLOW_IDENTITY_RUNS:-}
reuse=1
[ -n "$work" ] || { work=$(mktemp -d /tmp/cmpflow-identity.XXXXXX); reuse=0; }
src_of() { sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$1/CMakeCache.txt"; }
here=$(cd "$(dirname "$0")" && pwd)
status=0
for g in "${graphs[@]}"; do
  for side in old new; do
    [ $reuse -eq 1 ] && continue
    b=${!side}; src=$(src_of "$b")
    (cd "$src" && "$b/bin/cmpflow" run "graphs/$g.yaml" --threads "$threads" --quiet \
        --out "$work/$side-$g" --cache "$work/cache-$side") > "$work/$side-$g.log" 2>&1 ||
      { echo "$g: the $side build failed, see $work/$side-$g.log"; status=1; continue 2; }
  done
  "$here/same-outputs.sh" "$work/old-$g" "$work/new-$g" "$g (--threads $threads)" || status=1
done
if [ $status -eq 0 ] && [ $reuse -eq 0 ]; then rm -rf "$work"; else echo "runs kept in $work"; fi
exit $status
