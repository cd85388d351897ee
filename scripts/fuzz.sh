#!/usr/bin/env bash
# Builds the libFuzzer target for scene reading and validation with clang
# (DRAGONFIRE_FUZZ=ON: -fsanitize=fuzzer,address,undefined) into build-fuzz/
# and fuzzes it for a fixed time, starting from the shipped scenes and the
# committed corpus (tests/fuzz/corpus/). Any crash, sanitizer report, contract
# violation, timeout or out-of-memory fails the script and leaves the input in
# build-fuzz/artifacts/. Environment: DRAGONFIRE_FUZZ_DIR (build folder),
# DRAGONFIRE_FUZZ_SECONDS (default 60).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${DRAGONFIRE_FUZZ_DIR:-build-fuzz}"
seconds="${DRAGONFIRE_FUZZ_SECONDS:-60}"

# Only the reader is fuzzed: the backends stay out of this build.
flags="-O1 -g1 -DNDEBUG"  # as the sanitizer suite: half the build time of -O2 -g
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDRAGONFIRE_FUZZ=ON \
  -DDRAGONFIRE_WITH_OPENMP=OFF -DDRAGONFIRE_WITH_OPENCL=OFF -DDRAGONFIRE_BUILD_BENCH=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target dragonfire_fuzz_scene
# clang, libFuzzer's runtime and llvm-ar must come from install-deps.sh too.
bash scripts/check-deps.sh "$dir"

# The first folder collects what the fuzzer finds (kept between local runs);
# the seed folders are only read. artifacts/ holds this run's failure only.
# A fixed -seed makes CI's run repeatable (DRAGONFIRE_FUZZ_SEED to explore).
rm -rf "$dir/artifacts"
mkdir -p "$dir/corpus" "$dir/artifacts"
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
status=0
"$dir/tests/fuzz/dragonfire_fuzz_scene" -seed="${DRAGONFIRE_FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=8192 -dict=tests/fuzz/scene.dict -print_final_stats=1 \
  -artifact_prefix="$dir/artifacts/" "$dir/corpus" scenes tests/fuzz/corpus || status=$?
if [ "$status" -ne 0 ]; then
  echo "fuzz.sh: the fuzzer failed (exit $status); the input is in $dir/artifacts/:" >&2
  ls -l "$dir/artifacts/" >&2
  echo "replay it with: $dir/tests/fuzz/dragonfire_fuzz_scene $dir/artifacts/<file>" >&2
  exit 1
fi
