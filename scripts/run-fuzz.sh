#!/usr/bin/env bash
# Builds the rig-protocol fuzzer (libFuzzer + ASan + UBSan, clang) in its own build directory and
# runs it for a bounded time. Usage: scripts/run-fuzz.sh [SECONDS] (default 60). Exits non-zero on
# any finding; the crashing input is left in build/fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build/fuzz
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DWPG_BUILD_FUZZERS=ON -DWPG_BUILD_TESTS=OFF -DWPG_BUILD_BENCHMARKS=OFF \
  -DWPG_BUILD_EXAMPLES=OFF -DWPG_INSTALL=OFF >/dev/null
cmake --build "$build" --target fuzz_protocol
mkdir -p "$build/corpus"
cd "$build"
./tests/fuzz/fuzz_protocol -max_total_time="$seconds" -max_len=2100 -print_final_stats=1 \
  -artifact_prefix=./ corpus
