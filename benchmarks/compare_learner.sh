#!/usr/bin/env bash
# The Learner's per-trial overhead (bench_learner, BM_LearnerTrialOverhead: no rig, log and
# checkpoint off/on) of this tree against an older commit, measured in the same run: the older
# bench_learner is built in a temporary worktree, then the two are run alternately ROUNDS times
# and the ratio new/old of each round's medians is printed.
# Usage: benchmarks/compare_learner.sh BUILD_DIR [OLD_REV (default f48c527)] [ROUNDS (default 3)]
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR [OLD_REV] [ROUNDS]}
rev=${2:-f48c527}
rounds=${3:-3}
new="$build/benchmarks/bench_learner"
[[ -x $new ]] || { echo "$0: $new not built (cmake --build $build --target bench_learner)" >&2; exit 2; }
old_tree=$(mktemp -d "${TMPDIR:-/tmp}/wpg-old-XXXXXX")
trap 'git worktree remove --force "$old_tree" >/dev/null 2>&1 || rm -rf "$old_tree"' EXIT
git worktree add --detach "$old_tree" "$rev" >/dev/null
cmake --preset release -S "$old_tree" >/dev/null
cmake --build "$old_tree/build/release" --target bench_learner >/dev/null
old="$old_tree/build/release/benchmarks/bench_learner"
medians() {  # bench -> "arg microseconds" lines
  "$1" --benchmark_filter=BM_LearnerTrialOverhead --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true 2>/dev/null |
    awk '/_median/ { split($1, a, "/"); sub("_median", "", a[2]); print a[2], $2 }'
}
echo "== load: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores; old = $rev"
echo "round files           old_us  new_us  new/old"
labels=("no files" "log" "checkpoint" "log+checkpoint")
for round in $(seq 1 "$rounds"); do
  paste <(medians "$old") <(medians "$new") | while read -r arg o _ n; do
    printf '%5d %-15s %7.1f %7.1f  %.3f\n' "$round" "${labels[$arg]}" "$o" "$n" \
      "$(echo "$n / $o" | bc -l)"
  done
done
