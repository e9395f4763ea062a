#!/usr/bin/env bash
# The SDK from outside the tree: `cmake --install` into a temporary prefix, MOVE the prefix
# (relocation), then, from a directory outside the source tree, with nothing of the build
# environment set:
#   - the layout is there and no installed file holds a path of the source or build tree or of
#     the prefix it was installed to;
#   - examples/out-of-tree-plugin configures with find_package(cmpflow 0.2), builds, and its test
#     (cmpflow/testing.hpp) and its graph (run by the installed cmpflow) pass;
#   - the user's own copy of that graph (`extends: cmpflow:examples/numbers.yaml`) runs with the
#     installed cmpflow: the plugin's node counts what it must, and the second run restores its
#     Histogram from the cache (the type's serializer);
#   - `cmpflow inspect` shows each plugin's file: the installed ones under the moved prefix, the
#     example's in its build directory;
#   - a graph naming a stock graph that does not exist, or one outside the search path, gets
#     file:line:col and where it looked;
#   - pkg-config's cmpflow.pc builds the README's plugin by hand;
#   - with the domain plugins installed: the moved prefix finds its URDF and object sets.
#
#   install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
. "$(dirname "$0")/common.sh"
sdk_scratch cmpflow-sdk
t0=$(date +%s)

cmake --install "$build" --prefix "$work/installed" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
mv "$work/installed" "$work/moved"
P=$work/moved
echo "installed and moved to $P ($(( $(date +%s) - t0 )) s)"

for f in bin/cmpflow bin/cll_paired bin/weight_variance lib/libcmpflow_framework.so \
         lib/libcmpflow_types.so lib/cmpflow/libcmpflow_examples.so \
         lib/cmpflow/libcmpflow_common_types.so include/cmpflow/plugin.hpp \
         include/cmpflow/testing.hpp include/cmpflow/data_dir.hpp include/cmpflow/types/scene.hpp \
         include/cmpflow/dataset/dataset.hpp include/cmpflow/report/table.hpp \
         include/cmpflow/policy/policy.hpp share/cmpflow/graph.schema.json share/cmpflow/schemas/graph.schema.json \
         share/cmpflow/graphs/examples/numbers.yaml lib/cmake/cmpflow/cmpflowConfig.cmake \
         lib/cmake/cmpflow/cmpflowConfigVersion.cmake lib/cmake/cmpflow/cmpflowTargets.cmake \
         lib/cmake/cmpflow/cmpflowPlugin.cmake lib/pkgconfig/cmpflow.pc; do
  [ -f "$P/$f" ] || fail "the install has no $f"
done
full=0
if [ -f "$build/lib/cmpflow/libcmpflow_baxter.so" ]; then
  full=1
  for f in share/cmpflow/urdf/baxter.urdf share/cmpflow/objects/cubes.yaml \
           share/cmpflow/objects/ycb.yaml share/cmpflow/graphs/deploy.yaml \
           share/cmpflow/graphs/datasets/cubes-5000.yaml lib/cmpflow/libcmpflow_baxter.so \
           lib/cmpflow/libcmpflow_scene.so lib/cmpflow/libcmpflow_learning.so \
           lib/cmpflow/libcmpflow_eval.so lib/libcmpflow_draw.so; do
    [ -f "$P/$f" ] || fail "the install has no $f"
  done
fi
# The Python package: installed beside the libraries and importable from there.
[ -f "$P/lib/python3/dist-packages/cmpflow/datasets.py" ] || fail "the install has no Python package"
if [ -x /usr/bin/python3 ]; then
  got=$(cd / && PYTHONPATH="$P/lib/python3/dist-packages" /usr/bin/python3 -c \
        'import cmpflow.primitives, cmpflow.runs, os; print(os.path.dirname(cmpflow.__file__))') ||
    fail "the installed Python package does not import"
  [ "$got" = "$P/lib/python3/dist-packages/cmpflow" ] || fail "python imported cmpflow from $got"
fi
[ -z "$(find "$P" -type l)" ] || fail "the install holds symbolic links: $(find "$P" -type l | head -3)"
for path in "$src" "$build" "$work/installed"; do
  if hits=$(grep -rlF -- "$path" "$P"); then fail "installed files hold the path $path: $hits"; fi
done

# A user's folder, outside the source tree.
mkdir -p "$work/user"
cd "$work/user"
"$P/bin/cmpflow" --version | grep -q "^cmpflow 0\." || fail "cmpflow --version"

# The example project, against the moved prefix.
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$src/examples/out-of-tree-plugin" -B "$work/example" -DCMAKE_PREFIX_PATH="$P" \
      -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" > "$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; fail "configuring the example against the installed cmpflow"; }
grep -q "cmpflow_DIR.*$P/lib/cmake/cmpflow" "$work/example/CMakeCache.txt" ||
  fail "the example did not find cmpflow in the moved prefix"
cmake --build "$work/example" -j2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "building the example"; }
ctest --test-dir "$work/example" --output-on-failure > "$work/ctest.log" 2>&1 ||
  { cat "$work/ctest.log"; fail "the example's tests"; }
expect_in "$work/ctest.log" "100% tests passed, 0 tests failed out of 2" "the example's ctest"
plugin=$work/example/lib/cmpflow/libcmpflow_histogram.so
[ -f "$plugin" ] || fail "the example built no $plugin"
echo "example configured, built and tested ($(( $(date +%s) - t0 )) s)"

# The version file (SameMinorVersion while 0.x) and cmpflow_add_plugin's checks of its arguments.
project_with() {  # project_with DIR FIND_PACKAGE_VERSION PLUGIN_NAME: configure, output in DIR/log
  mkdir -p "$1"
  printf 'cmake_minimum_required(VERSION 3.22)\nproject(p LANGUAGES CXX)\nfind_package(cmpflow %s REQUIRED)\ncmpflow_add_plugin(%s SOURCES p.cpp)\n' "$2" "$3" > "$1/CMakeLists.txt"
  touch "$1/p.cpp"
  cmake -S "$1" -B "$1/build" -DCMAKE_PREFIX_PATH="$P" > "$1/log" 2>&1
}
if project_with "$work/old" 0.1 p; then fail "find_package(cmpflow 0.1) accepted $("$P/bin/cmpflow" --version)"; fi
expect_in "$work/old/log" "The following configuration files were considered but not accepted" "find_package(cmpflow 0.1)"
if project_with "$work/badname" 0.2 my-plugin; then fail "cmpflow_add_plugin took the name my-plugin"; fi
expect_in "$work/badname/log" "cmpflow_add_plugin: NAME 'my-plugin' may hold only letters, digits and '_'" "a bad plugin name"

# inspect: where each plugin was loaded from.
"$P/bin/cmpflow" inspect --plugin-path "$work/example/lib/cmpflow" > inspect.txt
expect_in inspect.txt "histogram 1.0.0  ($plugin)" "cmpflow inspect"
expect_in inspect.txt "examples 0.1.0  ($P/lib/cmpflow/libcmpflow_examples.so)" "cmpflow inspect"
expect_in inspect.txt "Histogram  counts of numbers in equal-width bins  (histogram)" "cmpflow inspect"
expect_in inspect.txt "$P/share/cmpflow/graphs  (stock graphs)" "cmpflow inspect"
"$P/bin/cmpflow" inspect histogram.Count --plugin-path "$work/example/lib/cmpflow" > type.txt
expect_in type.txt "file: $plugin" "cmpflow inspect histogram.Count"

# The user's graph: extends the stock graph by name; the plugin through the environment.
cp "$src/examples/out-of-tree-plugin/graphs/histogram.yaml" my-histogram.yaml
export CMPFLOW_PLUGIN_PATH=$work/example/lib/cmpflow
run() { "$P/bin/cmpflow" run my-histogram.yaml --set noise=0 --threads 2 --quiet --explain \
          --cache "$work/cache" "$@"; }
run --out "$work/run1" > run1.txt 2>&1 || { cat run1.txt; fail "the user's graph"; }
# (0.001 i)^2 for i < 1000: 708 below 0.5 in 10 bins, 292 (i >= 708) at or above it.
expect_in "$work/run1/log.txt" "708 numbers in 10 bins, 292 outside" "the histogram node's log"
grep -qE "^  histogram +histogram.Count +ran" run1.txt || { cat run1.txt; fail "histogram did not run"; }
run --out "$work/run2" > run2.txt 2>&1 || { cat run2.txt; fail "the user's graph, second run"; }
grep -qE "^  histogram +histogram.Count +restored" run2.txt ||
  { cat run2.txt; fail "the Histogram was not restored from the cache"; }
expect_in "$work/run1/manifest.yaml" "$P/share/cmpflow/graphs/examples/numbers.yaml" "the manifest's files"
echo "the user's graph ran twice, restored the second time ($(( $(date +%s) - t0 )) s)"

# A stock name that resolves nowhere, and one that leaves the search path.
printf 'cmpflow: 1\nextends: cmpflow:examples/numbrs.yaml\nname: x\n' > missing.yaml
if "$P/bin/cmpflow" check missing.yaml > missing.txt 2>&1; then fail "a missing stock graph passed"; fi
expect_in missing.txt "missing.yaml:2:10: error: extends: graph 'cmpflow:examples/numbrs.yaml' not found in the graph search path: looked for $P/share/cmpflow/graphs/examples/numbrs.yaml (stock graphs)" "a missing stock graph"
expect_in missing.txt "(did you mean 'examples/numbers.yaml'?)" "a missing stock graph"
printf 'cmpflow: 1\nname: x\ninclude: [cmpflow:../graphs/examples/numbers.yaml]\n' > escape.yaml
if "$P/bin/cmpflow" check escape.yaml > escape.txt 2>&1; then fail "a name leaving the search path passed"; fi
expect_in escape.txt "escape.yaml:3:11: error: include: graph name 'cmpflow:../graphs/examples/numbers.yaml' leaves the graph search path" "a name with .."

# pkg-config: the README's plugin, compiled by hand.
export PKG_CONFIG_PATH=$P/lib/pkgconfig
mkdir -p "$work/pc"
# shellcheck disable=SC2046
g++ -shared -fPIC -fvisibility=hidden -o "$work/pc/libcmpflow_hello.so" \
    "$src/docs/examples/hello/hello.cpp" $(pkg-config --cflags --libs cmpflow) ||
  fail "compiling a plugin with pkg-config's flags"
"$P/bin/cmpflow" inspect hello.Greet --plugin-path "$work/pc" > hello.txt
expect_in hello.txt "file: $work/pc/libcmpflow_hello.so" "a pkg-config-built plugin"

# The moved prefix finds its URDF and object sets (check fingerprints both into the keys).
if [ $full -eq 1 ]; then
  unset CMPFLOW_PLUGIN_PATH
  "$P/bin/cmpflow" check "$P/share/cmpflow/graphs/tiny-e2e.yaml" > tiny.txt 2>&1 ||
    { cat tiny.txt; fail "the moved prefix's tiny-e2e graph"; }
  expect_in tiny.txt "ok (" "cmpflow check tiny-e2e.yaml"
fi
echo "sdk install test passed ($(( $(date +%s) - t0 )) s)"
