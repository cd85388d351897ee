#!/usr/bin/env bash
# Installs every Debian 12 package that the build, the tests (OpenCL on PoCL),
# the sanitizer run, the fuzzer and the quickstart need. Idempotent: when
# every package is installed already it changes nothing and needs no network.
# scripts/check-deps.sh checks this list against what a build really uses;
# `install-deps.sh --list` prints it.
set -euo pipefail

PACKAGES=(
  # compilers and build tools (GCC with its ASan/UBSan/OpenMP runtimes)
  build-essential cmake ninja-build
  # libraries the code includes and links
  nlohmann-json3-dev libglm-dev libcli11-dev libopenimageio-dev
  # Debian 12's OpenImageIO CMake config requires its tools' binaries to exist,
  # and loads Imath's config (reached only through a virtual package otherwise)
  openimageio-tools libimath-dev
  # OpenVDB for volumes/fire.NNNN.vdb (core/io/vdb_writer.cpp); its find module
  # requires Boost.Iostreams, whose -dev package brings the Boost headers
  # (boost/uuid) that OpenVDB's own headers include
  libopenvdb-dev libboost-iostreams-dev
  # OpenCL: headers, the ICD loader, PoCL as the CPU device
  opencl-c-headers ocl-icd-opencl-dev pocl-opencl-icd
  # tests and benchmarks; pkg-config: the consumer test of dragonfire.pc
  libgtest-dev libgmock-dev libbenchmark-dev pkgconf
  # clang: the OpenCL C syntax tests, and libFuzzer with its sanitizer runtimes;
  # llvm: llvm-symbolizer for readable fuzzer stack traces, and the llvm-ar
  # that CMake archives with under clang
  clang libclang-rt-14-dev llvm
  # the Python module: a venv with pip, and the headers the extension compiles against
  python3-venv python3-dev
  # lists OpenCL platforms and devices independently of dragonfire (diagnosis)
  clinfo
)

if [ "${1:-}" = "--list" ]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
fi

missing=()
for package in "${PACKAGES[@]}"; do
  if [ "$(dpkg-query -W -f='${db:Status-Status}' "$package" 2>/dev/null)" != "installed" ]; then
    missing+=("$package")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null; then
    echo "install-deps: error: not root and sudo is missing (expected: run as root, or install sudo)" >&2
    exit 1
  fi
  SUDO=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
export DEBIAN_FRONTEND=noninteractive
# apt's progress goes to a log, shown only when something fails.
if ! { "${SUDO[@]}" apt-get update -qq && "${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  cat "$log" >&2
  echo "install-deps: error: apt-get failed (see above)" >&2
  exit 1
fi
echo "install-deps: done"
