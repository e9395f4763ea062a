#!/usr/bin/env bash
# `cmpflow new plugin` from an installed cmpflow: install into a temporary prefix, move it, then,
# from a directory outside the source tree with nothing of the build environment set:
#   - `cmpflow new plugin mytool` writes the project; it configures with find_package(cmpflow 0.2)
#     against the moved prefix, builds, its test (cmpflow/testing.hpp) and its graph pass, and the
#     installed cmpflow runs its graph with the plugin (the node scales what it must);
#   - a bad name, an existing directory, a missing parent and a wrong kind are refused with their
#     messages, and nothing is written.
#
#   scaffold_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
. "$(dirname "$0")/common.sh"
sdk_scratch cmpflow-scaffold
t0=$(date +%s)

cmake --install "$build" --prefix "$work/installed" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
mv "$work/installed" "$work/moved"
P=$work/moved
lap "installed and moved to $P"

mkdir -p "$work/user"
cd "$work/user"
"$P/bin/cmpflow" new plugin mytool > new.txt 2>&1 || { cat new.txt; fail "cmpflow new plugin mytool"; }
expect_in new.txt "wrote the plugin project mytool in mytool:" "cmpflow new plugin"
expect_in new.txt "-DCMAKE_PREFIX_PATH=$P " "cmpflow new plugin's next step"
for f in CMakeLists.txt src/mytool.cpp tests/mytool_test.cpp graphs/mytool.yaml README.md; do
  [ -f "mytool/$f" ] || fail "cmpflow new plugin wrote no mytool/$f"
  expect_in new.txt "  $f" "cmpflow new plugin's list of files"
done
expect_in mytool/CMakeLists.txt "find_package(cmpflow 0.2 REQUIRED)" "the generated CMakeLists.txt"
if grep -rn "@NAME@" mytool; then fail "the generated project holds an unreplaced @NAME@"; fi
lap "cmpflow new plugin mytool"

launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S mytool -B mytool/build -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
      "${launcher[@]}" > configure.log 2>&1 || { cat configure.log; fail "configuring mytool"; }
grep -q "cmpflow_DIR.*$P/lib/cmake/cmpflow" mytool/build/CMakeCache.txt ||
  fail "mytool did not find cmpflow in the moved prefix"
lap "configured mytool"
cmake --build mytool/build -j2 > build.log 2>&1 || { cat build.log; fail "building mytool"; }
[ -f mytool/build/lib/cmpflow/libcmpflow_mytool.so ] || fail "mytool built no plugin"
lap "built mytool"
ctest --test-dir mytool/build --output-on-failure > ctest.log 2>&1 || { cat ctest.log; fail "mytool's tests"; }
expect_in ctest.log "100% tests passed, 0 tests failed out of 2" "mytool's ctest"
lap "mytool's tests passed"

# The graph, run by the installed cmpflow: 0..99 doubled, then 0..99 tripled (--set factor=3).
"$P/bin/cmpflow" inspect mytool.Scale --plugin-path mytool/build/lib/cmpflow > inspect.txt
expect_in inspect.txt "file: $work/user/mytool/build/lib/cmpflow/libcmpflow_mytool.so" "cmpflow inspect mytool.Scale"
expect_in inspect.txt "what each number is multiplied by" "the param's doc in inspect"
export CMPFLOW_PLUGIN_PATH=$work/user/mytool/build/lib/cmpflow
for factor in 2 3; do
  "$P/bin/cmpflow" run mytool/graphs/mytool.yaml --set factor=$factor --threads 2 --quiet \
    --out "run$factor" --cache "$work/cache" > "run$factor.txt" 2>&1 || { cat "run$factor.txt"; fail "mytool's graph"; }
done
# The stock Report's table: count, mean and sample standard deviation of 0..99 scaled.
expect_in run2/report/report.md "# mytool: numbers scaled by 2" "mytool's graph (factor 2)"
expect_in run2/report/report.md "| 100 | 99 | 58.0" "mytool's graph (factor 2)"
expect_in run3/report/report.md "| 100 | 148.5 | 87.0" "mytool's graph (factor 3)"
unset CMPFLOW_PLUGIN_PATH
lap "the installed cmpflow ran mytool's graph"

# Refusals: each says what is wrong, exits 2 and writes nothing.
refused() {  # refused MESSAGE ARGS...: cmpflow new ARGS fails with MESSAGE and writes nothing
  local msg=$1; shift
  local before; before=$(find . | sort)
  if "$P/bin/cmpflow" new "$@" > refused.txt 2>&1; then fail "cmpflow new $* succeeded"; else rc=$?; fi
  [ "$rc" -eq 2 ] || { cat refused.txt; fail "cmpflow new $*: exit code $rc, not 2"; }
  expect_in refused.txt "$msg" "cmpflow new $*"
  rm refused.txt
  [ "$(find . | sort)" = "$before" ] || fail "cmpflow new $* wrote something"
}
refused "cmpflow: plugin name 'my-tool' contains '-' (U+002D); use ASCII letters, digits and '_' (the name is also the plugin's C++ namespace and library name)" plugin my-tool
refused "cmpflow: plugin name 'mytöol' contains 'ö' (U+00F6); use ASCII letters, digits and '_' (the name is also the plugin's C++ namespace and library name)" plugin mytöol
refused "cmpflow: plugin name '2tool' starts with '2'; a plugin name starts with an ASCII letter" plugin 2tool
refused "cmpflow: mytool already exists; give a new directory: cmpflow new plugin mytool DIR" plugin mytool
touch other
refused "cmpflow: other already exists; give a new directory: cmpflow new plugin tool2 DIR" plugin tool2 other
refused "cmpflow: cannot write nowhere/tool3: directory $work/user/nowhere does not exist" plugin tool3 nowhere/tool3
refused "cmpflow: \`cmpflow new\` cannot make a 'graph'; it makes a plugin: cmpflow new plugin NAME [DIR]" graph x
refused "cmpflow: \`cmpflow new plugin\` takes NAME and an optional DIR: cmpflow new plugin NAME [DIR]" plugin
lap "the refusals"
echo "scaffold test passed"
