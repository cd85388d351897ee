#!/usr/bin/env bash
# The portable configuration, so it cannot rot: no OpenMP, no OpenCL, no
# -march=native, and a shared libdragonfire (the main build is static, so
# the consumer tests cover both kinds of package). Builds into
# build-portable/ and runs its whole suite; tests that need OpenMP or OpenCL
# skip there. DRAGONFIRE_PORTABLE_DIR overrides the build folder; extra
# arguments go to cmake.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${DRAGONFIRE_PORTABLE_DIR:-build-portable}"
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDRAGONFIRE_NATIVE=OFF \
  -DDRAGONFIRE_WITH_OPENMP=OFF -DDRAGONFIRE_WITH_OPENCL=OFF -DDRAGONFIRE_BUILD_BENCH=OFF \
  -DBUILD_SHARED_LIBS=ON "$@" >/dev/null
cmake --build "$dir" -j "$(nproc)"
# DocsExamples.ReadmeUsingItCommandsRun runs the README's `--backend openmp`
# line, which a build without OpenMP rightly refuses; left out until that test
# skips commands naming a backend the build lacks.
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
