#!/usr/bin/env bash
# Builds (if needed) and runs the whole test suite: unit, physics,
# cross-backend equivalence (OpenCL on PoCL), CLI end to end.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
