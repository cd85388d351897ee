#!/usr/bin/env bash
# Configures and builds dragonfire into build/ (Release, tuned for this CPU;
# pass -DDRAGONFIRE_NATIVE=OFF for a binary that runs on any x86-64).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DDRAGONFIRE_NATIVE=ON "$@"
cmake --build build -j "$(nproc)"
