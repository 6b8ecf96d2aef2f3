#!/usr/bin/env bash
# Installs every Debian 12 package strnav needs to build, test and run.
# Idempotent: when all packages are present it does nothing (no apt-get call).
# Run as root (or with sudo available). Uses --no-install-recommends.
# `install-deps.sh sanitize` also installs what the sanitizer build and the fuzzers
# need (make sanitize, make fuzz-smoke: clang 14, its runtimes and libFuzzer).
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git clang-format
  # numerics and solvers
  libeigen3-dev libceres-dev coinor-libipopt-dev libnlopt-dev libnlopt-cxx-dev
  libsuitesparse-dev
  # perception and IO
  libpcl-dev mpi-default-dev libopencv-dev libpng-dev libnetpbm-dev libyaml-cpp-dev
  libbz2-dev
  # ROS1 bags (librosbag's CMake/pkg-config files are broken on Debian 12; see
  # cmake/StrnavDependencies.cmake for how the libraries are found)
  librosbag-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libtf2-msgs-dev pluginlib-dev librcpputils-dev libament-index-cpp-dev
  python3-rosbag
  # ROS1 nodes (apps/ros: strnav_node, strnav_sim_node) and the tools their tests run
  libroscpp-dev libtf2-ros-dev libtf2-geometry-msgs-dev libstd-msgs-dev
  libdiagnostic-msgs-dev libvisualization-msgs-dev
  python3-rosmaster python3-roslaunch python3-rosparam python3-rostopic rosout
  # CLI, formatting, logging
  libcli11-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # charts
  gnuplot-nox
)
SANITIZE_PACKAGES=(
  # clang with ASan/UBSan runtimes, libFuzzer, llvm-symbolizer for stack traces
  clang-14 llvm-14 libclang-rt-14-dev libfuzzer-14-dev
)
for group in "$@"; do
  case "$group" in
    sanitize) PACKAGES+=("${SANITIZE_PACKAGES[@]}") ;;
    *) echo "install-deps: unknown group '$group' (known: sanitize)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: missing packages (${missing[*]}) and not root; run as root" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
