#!/usr/bin/env bash
# cmpflow's one entry point on a fresh Debian 12 machine:
#   ./run.sh demo   install what is missing, configure, build (Release), run graphs/demo.yaml
#   ./run.sh test   the same set-up, then the whole test suite through CTest
#   ./run.sh build  the set-up and build only
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${CMPFLOW_BUILD_DIR:-build}
JOBS=${CMPFLOW_JOBS:-$(nproc)}

# Every Debian package any part of cmpflow needs, settled once (see docs/setup in README).
PACKAGES=(
  cmake g++ make pkg-config git
  libeigen3-dev libopencv-dev libyaml-cpp-dev
  libbullet-dev liburdfdom-dev
  libtorch-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libhdf5-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtbb-dev clang-tidy
  liborocos-kdl-dev
)

usage() {
  cat <<'USAGE'
usage: ./run.sh <command>

  demo    install missing Debian packages, configure, build (Release), run graphs/demo.yaml
  test    the same set-up, then the whole test suite (ctest)
  build   the set-up and the build only

Environment: CMPFLOW_BUILD_DIR (default build), CMPFLOW_JOBS (default: all cores).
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
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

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
