#!/usr/bin/env bash
# Full disk during a cache write: graphs/tiny-e2e.yaml runs with a file-size limit (ulimit -f,
# SIGXFSZ ignored, so a write past the limit fails with EFBIG as on a full disk) that the first
# large cache entry (the rendered images' stream) exceeds, then one that only the dataset file
# exceeds. The node whose entry or file cannot be written must fail with an error naming it and
# the cause, the cache must hold no partial entry and no temporary (nor the run directory), and a
# run without the limit must then complete with the outputs of a clean run, bit for bit.
#
#   full_disk_test.sh CMPFLOW_BINARY SOURCE_DIR
set -euo pipefail
cmpflow=$1; src=$2
work=$(mktemp -d /tmp/cmpflow-full-disk.XXXXXX)
trap 'rm -rf "$work"' EXIT
run() { (cd "$src" && "$cmpflow" run graphs/tiny-e2e.yaml --threads 2 --quiet "$@"); }
run --out "$work/ref" --cache "$work/ref-cache" > "$work/ref.log" 2>&1 ||
  { cat "$work/ref.log"; echo "the reference run failed"; exit 1; }

status=0
# 160 KiB: the rendered images' cache entry (~170 KB) cannot be written; 200 KiB: it can, but the
# dataset the builder writes into the run directory (~240 KB) cannot.
for limit in 160 200; do
  rm -rf "$work/cache" "$work/full" "$work/next"
  set +e
  (ulimit -f $limit; trap '' XFSZ; run --out "$work/full" --cache "$work/cache") > "$work/full.log" 2>&1
  rc=$?
  set -e
  echo "with a $limit KiB file-size limit: exit $rc"
  grep -m1 "^error:" "$work/full.log" || true
  fail() { echo "FAIL ($limit KiB): $*"; status=1; }
  [ $rc -ne 0 ] || fail "the run succeeded although a write could not be made"
  [ $rc -eq 1 ] || fail "exit $rc, not 1 (a crash?)"
  grep -q "file-size limit\|disk .* is full" "$work/full.log" ||
    fail "the error does not say the disk (or the file-size limit) is full"
  for e in $(find "$work/cache" -mindepth 2 -maxdepth 2 -type d ! -path "$work/cache/tmp/*"); do
    [ -f "$e/meta.yaml" ] || fail "partial entry $e"
  done
  if [ -d "$work/cache/tmp" ] && [ -n "$(ls -A "$work/cache/tmp")" ]; then
    fail "temporaries left in the cache: $(ls "$work/cache/tmp")"
  fi
  leftover=$(find "$work/full" -name '.*.tmp-*' | head -3)
  [ -z "$leftover" ] || fail "temporaries left in the run directory: $leftover"
  grep -q "status: failed" "$work/full/manifest.yaml" || fail "the manifest does not say failed"
  run --out "$work/next" --cache "$work/cache" > "$work/next.log" 2>&1 ||
    { tail -5 "$work/next.log"; fail "the run after the full disk failed"; }
  "$src/tools/same-outputs.sh" --subset "$work/ref" "$work/next" "after the $limit KiB limit" ||
    status=1
done
exit $status
