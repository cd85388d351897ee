#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer + UndefinedBehaviorSanitizer
# (DRAGONFIRE_SANITIZE=ON, GCC) into build-asan/ and runs the test suite
# there, less two long figure tests (below); the first memory error, leak or
# undefined behaviour fails it.
# DRAGONFIRE_ASAN_DIR overrides the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${DRAGONFIRE_ASAN_DIR:-build-asan}"

# halt_on_error: a report fails the test that caused it. Leak detection stays
# on with no suppression, OpenCL on PoCL included (docs/backends.md,
# "Sanitizers and fuzzing", says why none is needed). intercept_tls_get_addr=0:
# GCC 12's runtime takes a malloc'd block of PoCL's dynamic TLS that happens
# to start 16 bytes into a page for a pre-2.25 glibc header and reads a wild
# range from it, and LeakSanitizer's exit scan then dies with "Tracer caught
# signal 11" in every test that ran OpenCL (fixed upstream in LLVM 17). Set
# before the build: the build runs the test binary to list its tests.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:intercept_tls_get_addr=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

# -O1 -g1: half the build time of -O2 -g on 2 cores (6 min against 13) for the
# same test time; the reports keep file and line.
flags="-O1 -g1 -DNDEBUG"
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
  -DDRAGONFIRE_SANITIZE=ON -DDRAGONFIRE_BUILD_BENCH=OFF "$@" >/dev/null
cmake --build "$dir" -j "$(nproc)"
# Two tests measure figures over long runs (breakaway rates of every shipped
# scene, the campfire's smoothness over 48 frames). They take 2.5 of the 6
# minutes under ASan and run no code the shorter tests do not: the main suite
# runs them.
figures='^(Breakaway\.ShippedScenesBreakAwayAtTheirFrequency|CoherentParticles\.CampfireIsSmoothAndChangesCoherently)$'
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" -E "$figures"
# The sanitizer runtimes come from GCC's packages: check they are installed.
bash scripts/check-deps.sh "$dir"
