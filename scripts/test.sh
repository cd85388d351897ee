#!/usr/bin/env bash
# The README's test command. Builds (if needed) and runs the whole test suite:
# unit, physics, cross-backend equivalence (OpenCL on PoCL), CLI end to end,
# the documented examples. Then checks that install-deps.sh lists every
# package this build uses (scripts/check-deps.sh, and its own test), runs the
# Python module's tests in a venv (scripts/test-python.sh), and runs the
# suite again under ASan + UBSan (scripts/test-sanitizers.sh) and
# once more in the portable configuration: no OpenMP, no OpenCL, a shared
# library (scripts/test-portable.sh).
# DRAGONFIRE_BUILD_DIR overrides the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${DRAGONFIRE_BUILD_DIR:-build}"
bash scripts/build.sh
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
bash scripts/test-check-deps.sh "$dir"
bash scripts/test-python.sh
bash scripts/test-sanitizers.sh
bash scripts/test-portable.sh
