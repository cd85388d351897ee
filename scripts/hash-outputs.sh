#!/usr/bin/env bash
# Fingerprints of every shipped scene's outputs, to prove a refactoring
# changed nothing observable: 12 frames on serial, one line per PNG and PLY
# ("scene kind frame sha256-prefix") and one per scene for stats.jsonl
# without timings_ms. Compare two runs with diff.
# Usage: scripts/hash-outputs.sh BUILD/cli/dragonfire OUTROOT > hashes.txt
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$1 root=$2
rm -rf "$root" && mkdir -p "$root"
for scene in scenes/*.json; do
  name=$(basename "$scene" .json)
  "$bin" simulate "$scene" -o "$root/$name" --frames 12 --particles --quiet --backend serial >/dev/null
  for file in "$root/$name"/frames/*.png "$root/$name"/particles/*.ply; do
    number=$(basename "$file" | grep -o '[0-9]\+' | sed 's/^0*//')
    echo "$name $(basename "$(dirname "$file")") $number $(sha256sum < "$file" | cut -c1-16)"
  done
  python3 -c '
import json, sys
for line in open(sys.argv[1]):
    if line.endswith("\n"):
        record = json.loads(line); record.pop("timings_ms", None); print(json.dumps(record, sort_keys=True))
' "$root/$name/stats.jsonl" | sha256sum | cut -c1-16 | sed "s/^/$name stats /"
done
