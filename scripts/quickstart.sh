#!/usr/bin/env bash
# Fresh Debian 12 machine to flame frames: installs the dependencies, builds,
# and simulates the default campfire into out/campfire/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/cli/dragonfire simulate scenes/campfire.json -o out/campfire
echo "frames: $(pwd)/out/campfire/frames"
echo "binary: $(pwd)/build/cli/dragonfire (to call it as dragonfire: export PATH=\"$(pwd)/build/cli:\$PATH\")"
