#!/usr/bin/env bash
# Paper Fig. 5 at the paper's evaluation length (docs/learning.md, "Fig. 5 at 40 recorded + 20
# settling periods"): learning_curves --figure fig5 with 40 recorded and 20 settling periods per
# trial, 10 seeds per sampler, then plot_learning.py's figure and statistics (Welch t and
# Mann-Whitney U of trials-to-90/95 % and of the final and late true rewards, printed).
# Writes OUT/learning_fig5_long.csv, OUT/learning_fig5_long_seeds.csv, OUT/learning_fig5_long.png
# and OUT/learning_fig5_long_stats.txt. About 4 min on 2 idle cores in Release.
# Usage: benchmarks/fig5_long.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:?usage: fig5_long.sh BUILD_DIR OUT_DIR}
out=${2:?usage: fig5_long.sh BUILD_DIR OUT_DIR}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$build/benchmarks/learning_curves" --figure fig5 --seeds 10 --periods-per-trial 40 \
  --settling-periods 20 --out "$scratch"
/usr/bin/python3 "$(dirname "$0")/plot_learning.py" "$scratch" >"$scratch/stats.txt"
cat "$scratch/stats.txt"
mkdir -p "$out"
cp "$scratch/learning_fig5.csv" "$out/learning_fig5_long.csv"
cp "$scratch/learning_fig5_seeds.csv" "$out/learning_fig5_long_seeds.csv"
cp "$scratch/learning_fig5.png" "$out/learning_fig5_long.png"
cp "$scratch/stats.txt" "$out/learning_fig5_long_stats.txt"
