#!/usr/bin/env bash
# No function over 80 lines without a reason: clang-tidy's readability-function-size over the
# project's own sources (framework/, plugins/, apps/, tools/), with the build's compile commands.
# Exceptions are listed, each with its reason, in tools/function-size-exceptions.txt
# ("file:function  reason"). Exit 1 when a function over the limit is not listed.
#   tools/function-size.sh [BUILD_DIR]     (CTest runs it as `function_size`)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
limit=80
command -v clang-tidy >/dev/null || { echo "function-size: clang-tidy not installed" >&2; exit 1; }
[ -f "$build/compile_commands.json" ] || { echo "function-size: no $build/compile_commands.json" >&2; exit 1; }
files=$(git ls-files 'framework/*.cpp' 'plugins/*.cpp' 'apps/*.cpp' 'tools/*.cpp' 2>/dev/null ||
        find framework plugins apps tools -name '*.cpp')
out=$(printf '%s\n' $files | xargs -P "${CMPFLOW_JOBS:-2}" -n 4 clang-tidy -p "$build" --quiet \
        --extra-arg=-Wno-unknown-warning-option \
        --checks='-*,readability-function-size' \
        --config="{CheckOptions: [{key: readability-function-size.LineThreshold, value: $limit}]}" \
        2>/dev/null | grep -E "warning: function '.*' exceeds recommended size" || true)
status=0
while IFS= read -r line; do
  [ -n "$line" ] || continue
  file=$(echo "$line" | cut -d: -f1 | sed "s#^$PWD/##")
  fn=$(echo "$line" | sed -E "s/.*function '([^']*)'.*/\1/")
  if grep -qF "$file:$fn " tools/function-size-exceptions.txt; then continue; fi
  echo "$file: $fn is over $limit lines (split it by what its parts are, or list it with the reason in tools/function-size-exceptions.txt)"
  status=1
done <<< "$out"
[ $status -eq 0 ] && echo "function-size: no function over $limit lines outside the listed exceptions"
exit $status
