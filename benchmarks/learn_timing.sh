#!/usr/bin/env bash
# Learning the period and the amplitude with the shape (paper sec. 6.1, docs/learning.md,
# "Learning the period and the amplitude"): wpg-learn --learn-period 0.8:1.6
# --learn-amplitude 0.02:0.04 from T = 1 s, A = 3 cm, 400 one-flap trials on MockPlate, 10 seeds.
# Writes OUT/learn_timing.csv (seed, trial, period_s, amplitude_m, reward of every trial) and
# OUT/learn_timing_final.csv (each seed's T and A after the last update, and whether they end
# within 5 % of the upper and lower bounds), then draws OUT/learn_timing.png.
# Usage: benchmarks/learn_timing.sh BUILD_DIR OUT_DIR [EXTRA wpg-learn FLAGS...]
set -euo pipefail
build=${1:?usage: learn_timing.sh BUILD_DIR OUT_DIR [FLAGS...]}
out=${2:?usage: learn_timing.sh BUILD_DIR OUT_DIR [FLAGS...]}
shift 2
learn="$build/examples/wpg-learn"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$out"
pids=()
for seed in $(seq 1 10); do  # two at a time: the machine has 2 cores
  "$learn" --quiet --seed "$seed" --learn-period 0.8:1.6 --learn-amplitude 0.02:0.04 "$@" \
    --log "$scratch/seed$seed.csv" &
  pids+=($!)
  if [ $((seed % 2)) -eq 0 ]; then wait "${pids[@]}"; pids=(); fi
done
wait "${pids[@]}" 2>/dev/null || true
/usr/bin/python3 "$(dirname "$0")/plot_learn_timing.py" "$scratch" "$out"
