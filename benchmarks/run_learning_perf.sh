#!/usr/bin/env bash
# The learner's performance figures of docs/performance.md, "Learning":
#   1. bench_learner: the learner's overhead per trial without the rig (a replayed MockPlate
#      record), with the CSV log and the checkpoint off/on, in $TMPDIR (default /tmp);
#   2. benchmarks/learner_reference.py: the same trial math in numpy/scipy, and the ratio to C++;
#   3. the wall time of one default 400-trial `wpg-learn` run on the mock (log and checkpoint in a
#      temporary directory on the same file system), by hyperfine if installed, else a bash loop.
# Usage: benchmarks/run_learning_perf.sh build/<release-dir> [runs]
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR [RUNS]}
runs=${2:-10}
learn="$build/examples/wpg-learn"
bench="$build/benchmarks/bench_learner"
for exe in "$learn" "$bench"; do
  [[ -x $exe ]] || { echo "$0: $exe not built (cmake --build $build --target wpg-learn bench_learner)" >&2; exit 2; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/wpg-learn-perf-XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "== load: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores; TMPDIR=${TMPDIR:-/tmp}"
echo "== bench_learner"
"$bench" --benchmark_min_time=0.5 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true

echo "== numpy/scipy reference"
/usr/bin/python3 "$(dirname "$0")/learner_reference.py" --bench "$bench"

echo "== wpg-learn, default 400-trial run on the mock, $runs runs"
cmd="$learn --log $work/log.csv --overwrite --quiet"
if command -v hyperfine >/dev/null; then
  hyperfine --warmup 1 --runs "$runs" --export-json "$work/hyperfine.json" "$cmd"
else
  for ((i = 0; i < runs; ++i)); do
    t0=$(date +%s.%N); $cmd; t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc
  done | awk '{s += $1; ss += $1 * $1; n++} END {m = s / n; printf "mean %.1f ms +- %.1f ms (sd, %d runs)\n", 1000 * m, 1000 * sqrt((ss - n * m * m) / (n - 1)), n}'
fi
echo "== the run's summary"
$learn --log "$work/log.csv" --overwrite --quiet 2>&1 | tail -5
