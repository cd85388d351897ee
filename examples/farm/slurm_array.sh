#!/usr/bin/env bash
# A dragonfire shot on a Slurm cluster as a job array (docs/farm.md, "Other
# farm managers"): one skeleton job writes a checkpoint at the end of every
# chunk, an array renders the chunks from those checkpoints, one job merges.
#
#   bash examples/farm/slurm_array.sh SCENE.json OUT FRAMES [CHUNK]
#
# Submits three jobs and returns; OUT must be on a file system every node
# sees, and `dragonfire` on every node's PATH. Every chunk is idempotent: a
# requeued task resumes after the frames its dead attempt finished.
# DRAGONFIRE_SBATCH_ARGS adds sbatch options (partition, account, ...).
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: $0 SCENE.json OUT FRAMES [CHUNK]" >&2
  exit 2
fi
if [ ! -f "$1" ]; then
  echo "$0: $1: no such scene file" >&2
  exit 2
fi
scene="$(realpath "$1")"
out="$(realpath -m "$2")"
frames="$3"
chunk="${4:-25}"
case "$frames$chunk" in
  *[!0-9]*) echo "$0: FRAMES and CHUNK are positive integers" >&2; exit 2 ;;
esac
if [ "$frames" -lt 1 ] || [ "$chunk" -lt 1 ]; then
  echo "$0: FRAMES and CHUNK are positive integers" >&2
  exit 2
fi
case "$scene$out" in
  *\'*) echo "$0: a path with a single quote cannot be passed to --wrap" >&2; exit 2 ;;
esac
tasks=$(( (frames + chunk - 1) / chunk ))
mkdir -p "$out/logs"
read -r -a extra <<< "${DRAGONFIRE_SBATCH_ARGS:-}"

# 1. The skeleton pass: the whole shot once, no images, a checkpoint per chunk.
skeleton=$(sbatch --parsable "${extra[@]}" --job-name=df-skeleton --output="$out/logs/skeleton.log" --wrap \
  "dragonfire simulate '$scene' -o '$out/skeleton' --frames $frames --no-render --checkpoint-every $chunk --quiet")

# 2. One array task per chunk, each in its own folder, from the checkpoint
#    before its first frame.
render=$(sbatch --parsable "${extra[@]}" --job-name=df-render --dependency="afterok:$skeleton" \
  --array="0-$((tasks - 1))" --requeue --output="$out/logs/chunk.%a.log" --wrap "
    set -e
    first=\$(( SLURM_ARRAY_TASK_ID * $chunk + 1 ))
    last=\$(( first + $chunk - 1 )); [ \$last -le $frames ] || last=$frames
    folder='$out'/chunk.\$(printf %04d \$first)
    mkdir -p \"\$folder/checkpoints\"
    if [ \$first -gt 1 ]; then
      cp '$out'/skeleton/checkpoints/state.\$(printf %04d \$(( first - 1 ))).dfstate \"\$folder/checkpoints/\"
    fi
    dragonfire simulate '$scene' -o \"\$folder\" --frame-range \$first-\$last --resume --quiet")

# 3. Merge: every chunk's files into OUT, stats.jsonl in frame order.
sbatch --parsable "${extra[@]}" --job-name=df-merge --dependency="afterok:$render" \
  --output="$out/logs/merge.log" --wrap "
    set -e
    for folder in '$out'/chunk.*; do
      for kind in frames particles; do
        if [ -d \"\$folder/\$kind\" ]; then mkdir -p '$out'/\$kind && mv \"\$folder/\$kind\"/* '$out'/\$kind/; fi
      done
    done
    cat '$out'/chunk.*/stats.jsonl > '$out'/stats.jsonl.tmp && mv '$out'/stats.jsonl.tmp '$out'/stats.jsonl
    rm -rf '$out'/chunk.* '$out'/skeleton" >/dev/null

echo "submitted: skeleton job $skeleton, render array $render ($tasks chunks of $chunk frames); logs in $out/logs"
