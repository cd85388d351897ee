#!/usr/bin/env bash
# Configures and builds dragonfire into build/ (Release, -DDRAGONFIRE_NATIVE=ON:
# -march=native, tuned for this CPU; pass -DDRAGONFIRE_NATIVE=OFF for a binary
# that runs on any x86-64, the CMake default). Extra arguments go to cmake;
# DRAGONFIRE_BUILD_DIR overrides the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${DRAGONFIRE_BUILD_DIR:-build}"
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDRAGONFIRE_NATIVE=ON "$@"
cmake --build "$dir" -j "$(nproc)"
