#!/usr/bin/env bash
# Do two run directories hold the same results? Compares every file the runs wrote, byte for
# byte — tables, datasets, models, verdicts, pictures — except the run's own bookkeeping
# (manifest.yaml, log.txt, timings.csv: times, paths, machine), and compares a CSV table with a
# `seconds` column (a training curve's wall time per epoch) with that column removed.
#
#   tools/same-outputs.sh [--subset] RUN_A RUN_B [LABEL]
#
# --subset: RUN_B may lack files of RUN_A (a run that restored its results from the cache skips
# the nodes nothing needed, and writes no artifacts for them); every file it has must be equal.
# Prints "LABEL: N files identical, M different" (and each difference); exit 0 when identical.
set -euo pipefail
subset=0
[ "${1:-}" = --subset ] && { subset=1; shift; }
[ $# -ge 2 ] || { sed -n 2,11p "$0" >&2; exit 2; }
a=$1; b=$2; label=${3:-$(basename "$b")}
# A CSV file without its `seconds` column (the whole file when it has none).
without_seconds() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "seconds") c = i }
           { if (c) { $c = ""; } print }' OFS=, "$1"
}
same_file() {
  cmp -s "$1" "$2" && return 0
  case "$1" in
    *.csv) head -1 "$1" | grep -q seconds && cmp -s <(without_seconds "$1") <(without_seconds "$2") ;;
    *) return 1 ;;
  esac
}
list() { (cd "$1" && find . -type f ! -name manifest.yaml ! -name log.txt ! -name timings.csv |
          sort); }
status=0
if [ $subset -eq 1 ]; then
  extra=$(comm -13 <(list "$a") <(list "$b"))
  if [ -n "$extra" ]; then echo "$label: files that $a lacks:"; echo "$extra"; status=1; fi
elif ! files_diff=$(diff <(list "$a") <(list "$b")); then
  echo "$label: the runs wrote different files:"; echo "$files_diff"; status=1
fi
same=0; differ=0
while read -r f; do
  if same_file "$a/$f" "$b/$f"; then
    same=$((same + 1))
  else
    differ=$((differ + 1)); echo "$label: differs: $f"; status=1
  fi
done < <(comm -12 <(list "$a") <(list "$b"))
echo "$label: $same files identical, $differ different"
exit $status
