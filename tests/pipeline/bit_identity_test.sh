#!/usr/bin/env bash
# Determinism the cache can trust: the same graph (graphs/tiny-e2e.yaml: data synthesis,
# planning, six trainings side by side, episodes), seed and thread count, run twice on this
# machine from nothing (--no-cache), gives the same bytes in every file it writes but the run's
# own bookkeeping (tools/same-outputs.sh): datasets, models, tables, verdicts, pictures.
#
#   bit_identity_test.sh CMPFLOW_BINARY SOURCE_DIR [THREADS]
set -euo pipefail
cmpflow=$1; src=$2; threads=${3:-2}
work=$(mktemp -d /tmp/cmpflow-identity.XXXXXX)
trap 'rm -rf "$work"' EXIT
for side in a b; do
  (cd "$src" && "$cmpflow" run graphs/tiny-e2e.yaml --threads "$threads" --quiet --no-cache \
      --out "$work/$side") > "$work/$side.log" 2>&1 ||
    { tail -5 "$work/$side.log"; echo "run $side failed"; exit 1; }
done
"$src/tools/same-outputs.sh" "$work/a" "$work/b" "tiny-e2e twice (--threads $threads)"
