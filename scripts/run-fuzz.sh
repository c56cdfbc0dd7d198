#!/usr/bin/env bash
# Builds the libFuzzer targets (libFuzzer + ASan + UBSan, clang) in their own build directory and
# runs each for a share of a bounded time: the rig protocol's decoder and parsers, and every text
# loader (the checkpoint's body, the optimiser, the generator, MockPlate's state, the trial log).
# Usage: scripts/run-fuzz.sh [SECONDS] (default 60): the protocol fuzzer gets a third of SECONDS,
# the five loaders share the rest equally (at least 2 s each). Each target keeps its corpus in
# build/fuzz/corpus/<target>, seeded by the loaders from real saved states on the first run.
# Exits non-zero on any finding (an input that takes over 10 s counts); the input is left in
# build/fuzz/ as <target>-crash-<hash> (or -leak-, -timeout-, -oom-).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build/fuzz
loaders=(fuzz_learner_state fuzz_optimizer fuzz_generator fuzz_mock_plate fuzz_trial_log)
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DWPG_BUILD_FUZZERS=ON -DWPG_BUILD_TESTS=OFF -DWPG_BUILD_BENCHMARKS=OFF \
  -DWPG_BUILD_EXAMPLES=OFF -DWPG_INSTALL=OFF >/dev/null
cmake --build "$build" --target fuzz_protocol "${loaders[@]}"
cd "$build"
run() {  # run TARGET SECONDS [libFuzzer flags...]
  local target=$1 time=$2
  shift 2
  mkdir -p "corpus/$target"
  echo "run-fuzz: $target for $time s"
  "./tests/fuzz/$target" -max_total_time="$time" -timeout=10 -print_final_stats=1 \
    -artifact_prefix="./$target-" "$@" "corpus/$target"
}
protocol=$((seconds / 3))
share=$(((seconds - protocol) / ${#loaders[@]}))
((share >= 2)) || share=2
run fuzz_protocol "$protocol" -max_len=2100
for target in "${loaders[@]}"; do
  run "$target" "$share" -max_len=4096
done
