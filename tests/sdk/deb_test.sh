#!/usr/bin/env bash
# The Debian package (cmake/CmpflowPackage.cmake): `cpack -G DEB` from the build directory, then
#   - the file name is cmpflow_<version>_amd64.deb and Depends: names runtime libraries, no -dev;
#   - `dpkg-deb --contents` holds the expected files under ./usr;
#   - `dpkg-deb -x` into a temporary root: its usr/bin/cmpflow, with usr/ as the prefix, inspects
#     its plugins from there and runs the stock graph examples/numbers.yaml by name;
#   - no file of the package holds the path of the build or the source tree.
# Skipped (exit 77) when cpack or dpkg-deb is missing.
#
#   deb_test.sh BUILD_DIR SOURCE_DIR VERSION
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd); version=$3
for tool in cpack dpkg-deb; do
  command -v $tool > /dev/null || { echo "SKIP: $tool is not installed (apt-get install cmake dpkg)"; exit 77; }
done
. "$(dirname "$0")/common.sh"
sdk_scratch cmpflow-deb
t0=$(date +%s)

(cd "$build" && cpack -G DEB -B "$work/pkg") > "$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack -G DEB"; }
deb=$work/pkg/cmpflow_${version}_amd64.deb
[ -f "$deb" ] || { ls "$work/pkg"; fail "cpack wrote no $(basename "$deb")"; }
echo "cpack -G DEB: $(basename "$deb"), $(( $(stat -c %s "$deb") / 1024 )) KiB ($(( $(date +%s) - t0 )) s)"

dpkg-deb --field "$deb" Package Version Architecture Depends > "$work/fields.txt"
expect_in "$work/fields.txt" "Package: cmpflow" "the package's name"
expect_in "$work/fields.txt" "Version: $version" "the package's version"
expect_in "$work/fields.txt" "Architecture: amd64" "the package's architecture"
depends=$(sed -n 's/^Depends: //p' "$work/fields.txt")
[ -n "$depends" ] || { cat "$work/fields.txt"; fail "the package has no Depends:"; }
for lib in libc6 libstdc++6 libyaml-cpp; do
  [[ "$depends" == *"$lib"* ]] || fail "Depends: names no $lib: $depends"
done
if [[ "$depends" == *"-dev"* ]]; then fail "Depends: names a -dev package: $depends"; fi

dpkg-deb --contents "$deb" | awk '{print $NF}' | sed 's|^\./||' > "$work/contents.txt"
for f in usr/bin/cmpflow usr/bin/cll_paired usr/bin/weight_variance \
         usr/lib/libcmpflow_framework.so usr/lib/libcmpflow_types.so \
         usr/lib/cmpflow/libcmpflow_examples.so usr/lib/cmpflow/libcmpflow_common_types.so \
         usr/include/cmpflow/plugin.hpp usr/include/cmpflow/testing.hpp \
         usr/include/cmpflow/types/scene.hpp usr/include/cmpflow/dataset/dataset.hpp \
         usr/lib/cmake/cmpflow/cmpflowConfig.cmake usr/lib/cmake/cmpflow/cmpflowConfigVersion.cmake \
         usr/lib/cmake/cmpflow/cmpflowTargets.cmake usr/lib/cmake/cmpflow/cmpflowPlugin.cmake \
         usr/lib/pkgconfig/cmpflow.pc usr/share/cmpflow/graph.schema.json \
         usr/share/cmpflow/graphs/examples/numbers.yaml \
         usr/lib/python3/dist-packages/cmpflow/datasets.py; do
  grep -qxF "$f" "$work/contents.txt" || fail "the package holds no $f"
done
if [ -f "$build/lib/cmpflow/libcmpflow_baxter.so" ]; then
  for f in usr/lib/cmpflow/libcmpflow_baxter.so usr/lib/cmpflow/libcmpflow_scene.so \
           usr/lib/cmpflow/libcmpflow_learning.so usr/share/cmpflow/urdf/baxter.urdf \
           usr/share/cmpflow/objects/cubes.yaml usr/share/cmpflow/graphs/deploy.yaml; do
    grep -qxF "$f" "$work/contents.txt" || fail "the package holds no $f"
  done
fi
if grep -v '^usr/' "$work/contents.txt" | grep -v '^$' | grep -q .; then
  fail "the package holds files outside /usr: $(grep -v '^usr/' "$work/contents.txt" | head -3)"
fi

dpkg-deb -x "$deb" "$work/root"
U=$work/root/usr
for path in "$src" "$build"; do
  if hits=$(grep -rlF -- "$path" "$work/root"); then fail "packaged files hold the path $path: $hits"; fi
done
mkdir "$work/user" && cd "$work/user"
"$U/bin/cmpflow" inspect > inspect.txt 2>&1 || { cat inspect.txt; fail "the package's cmpflow inspect"; }
expect_in inspect.txt "examples 0.1.0  ($U/lib/cmpflow/libcmpflow_examples.so)" "the package's cmpflow inspect"
expect_in inspect.txt "$U/share/cmpflow/graphs  (stock graphs)" "the package's cmpflow inspect"
printf 'cmpflow: 1\nextends: cmpflow:examples/numbers.yaml\nname: from-the-deb\n' > numbers.yaml
"$U/bin/cmpflow" run numbers.yaml --threads 2 --quiet --out run --cache cache > run.txt 2>&1 ||
  { cat run.txt; fail "the package's cmpflow running the stock graph examples/numbers.yaml"; }
[ -f run/manifest.yaml ] || fail "the run wrote no manifest"
expect_in run/manifest.yaml "$U/share/cmpflow/graphs/examples/numbers.yaml" "the run's manifest"
echo "deb test passed ($(( $(date +%s) - t0 )) s)"
