#!/usr/bin/env bash
# Tests scripts/check-deps.sh on a built folder: it must pass with the real
# install-deps.sh, and fail when a copy of install-deps.sh
# lacks a package the build needs and that nothing else listed pulls in.
#
#   bash scripts/test-check-deps.sh BUILD_DIR [PACKAGE...]
#
# Without PACKAGEs it removes, one at a time, each package the folder's
# configuration needs (openimageio-tools is the one issue 6 found missing).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="$1"
shift
needed=("$@")
option() { grep -q "^$1:BOOL=ON" "$dir/CMakeCache.txt"; }
if [ ${#needed[@]} -eq 0 ]; then
  # Each of these is used by the folder and pulled in by no other listed package.
  # (libgtest-dev is not among them: libgmock-dev depends on it; nor is
  # libimath-dev, which libopenvdb-dev depends on.)
  needed=(openimageio-tools libopenimageio-dev libgmock-dev libglm-dev nlohmann-json3-dev
          libcli11-dev ninja-build cmake clang libopenvdb-dev)
  if option DRAGONFIRE_FUZZ; then
    needed+=(libclang-rt-14-dev llvm)  # the fuzz build compiles with clang only
  else
    needed+=(build-essential)
  fi
  option DRAGONFIRE_WITH_OPENCL && needed+=(ocl-icd-opencl-dev opencl-c-headers pocl-opencl-icd)
  option DRAGONFIRE_BUILD_BENCH && needed+=(libbenchmark-dev)
fi
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

bash scripts/check-deps.sh "$dir" >"$scratch/out" 2>&1 || { cat "$scratch/out"; echo "test-check-deps: FAIL: check-deps.sh fails with the real list"; exit 1; }

listed="$(bash scripts/install-deps.sh --list)"
passed=0 failed=0
for package in "${needed[@]}"; do
  copy="$scratch/install-deps.sh"
  # Drop the package from the list (a whole word, wherever it stands).
  sed -E "s/(^|[[:space:]])$package([[:space:]]|\$)/\\1\\2/" scripts/install-deps.sh >"$copy"
  if ! grep -q -x -F "$package" <<<"$listed" || grep -q -x -F "$package" <<<"$(bash "$copy" --list)"; then
    echo "test-check-deps: FAIL: $package is not in install-deps.sh, or could not be removed from a copy"
    failed=$((failed + 1))
  elif bash scripts/check-deps.sh --cached --deps-script "$copy" "$dir" >"$scratch/out" 2>&1; then
    echo "test-check-deps: FAIL: check-deps.sh passes without $package"
    failed=$((failed + 1))
  elif grep -q "does not install" "$scratch/out"; then
    passed=$((passed + 1))
  else
    cat "$scratch/out"
    echo "test-check-deps: FAIL: check-deps.sh without $package failed for another reason"
    failed=$((failed + 1))
  fi
done
echo "test-check-deps: $dir: $passed of ${#needed[@]} removals caught (${needed[*]})"
[ "$failed" -eq 0 ]
