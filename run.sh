#!/usr/bin/env bash
# cmpflow's one entry point on a fresh Debian 12 machine:
#   ./run.sh demo   install what is missing, configure, build (Release), run graphs/demo.yaml
#   ./run.sh test   the same set-up, then the whole test suite through CTest
#   ./run.sh build  the set-up and build only
#   ./run.sh test-sanitize  the core (framework, plugins/common, the CLI, their tests) built again with
#                   clang under ASan+UBSan in build-sanitize/, its tests and short libFuzzer runs
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${CMPFLOW_BUILD_DIR:-build}
JOBS=${CMPFLOW_JOBS:-$(nproc)}

# Every Debian package any part of cmpflow needs, settled once (see docs/setup in README).
# libopenblas0-pthread: libtorch links libblas.so.3, which without it is the reference BLAS
# (torch::mm 1024² at 2.2 GFLOP/s, OpenBLAS 60-71 on one loaded core; the learning plugin keeps
# OpenBLAS's own pool at one thread, torch's threads doing the parallel work). python3-torch: the
# Python peers of tests/benchmarks, for ratios taken in one run, and cmpflow.models. python3-h5py,
# -numpy, -yaml: the Python package (python/) and its tests; python3-opencv: cmpflow.models' resize
# of images of another size (INTER_AREA, as the C++); python3-matplotlib: its example
# (python/examples/plot_samples.py). libgloo-dev: the headers of c10d's Gloo backend (apps/c10d,
# runs over many processes).
PACKAGES=(
  cmake g++ make pkg-config git
  libeigen3-dev libopencv-dev libopencv-contrib-dev fonts-dejavu-core libyaml-cpp-dev
  libbullet-dev liburdfdom-dev
  libtorch-dev libgloo-dev
  libopenblas0-pthread python3-torch python3-h5py python3-numpy python3-yaml python3-jsonschema
  python3-opencv python3-matplotlib
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libhdf5-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtbb-dev clang-tidy
  clang libfuzzer-14-dev
  liborocos-kdl-dev
  dpkg-dev
)

usage() {
  cat <<'USAGE'
usage: ./run.sh <command>

  demo    install missing Debian packages, configure, build (Release), run graphs/demo.yaml
  test    the same set-up, then the whole test suite (ctest)
  build   the set-up and the build only
  test-sanitize
          the set-up, then the core (framework, plugins/common, the CLI and their tests) built
          with clang, ASan and UBSan in build-sanitize/, its tests and the fuzzers' short runs

Environment: CMPFLOW_BUILD_DIR (default build), CMPFLOW_SANITIZE_DIR (default build-sanitize),
CMPFLOW_JOBS (default: all cores).
Arguments after `demo` go to `cmpflow run`, e.g. ./run.sh demo --set episodes=6
USAGE
}

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "run.sh: all ${#PACKAGES[@]} Debian packages present"
    return
  fi
  echo "run.sh: installing ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "run.sh: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
    sudo=sudo
  fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  install_missing
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

# The sanitizer tree: clang, CMPFLOW_CORE_ONLY + CMPFLOW_SANITIZE (cmake/CmpflowSanitize.cmake).
# Debug keeps assertions on; the sanitize module compiles at -O1.
build_sanitize() {
  install_missing
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$SANITIZE_DIR" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++ \
    -DCMPFLOW_CORE_ONLY=ON -DCMPFLOW_SANITIZE=ON "${launcher[@]}"
  cmake --build "$SANITIZE_DIR" -j "$JOBS"
}

SANITIZE_DIR=${CMPFLOW_SANITIZE_DIR:-build-sanitize}

cmd=${1:-}
[ $# -gt 0 ] && shift
case "$cmd" in
  demo)
    build
    exec "$BUILD_DIR/bin/cmpflow" run graphs/demo.yaml "$@"
    ;;
  test)
    build
    cd "$BUILD_DIR"
    exec ctest --output-on-failure -j "$JOBS" "$@"
    ;;
  build)
    build
    ;;
  test-sanitize)
    build_sanitize
    cd "$SANITIZE_DIR"
    # A sanitizer report fails the test that triggers it (UBSan is built not to recover).
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
    exec ctest --output-on-failure -j "$JOBS" "$@"
    ;;
  ""|-h|--help|help)
    usage
    [ -n "$cmd" ] || exit 2
    ;;
  *)
    echo "run.sh: unknown command '$cmd'" >&2
    usage >&2
    exit 2
    ;;
esac
