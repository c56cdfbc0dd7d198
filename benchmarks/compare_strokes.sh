#!/usr/bin/env bash
# Online learning on MockPlate with wpg-learn's defaults (400 one-flap trials, shell 10 %,
# eta 0.15), 10 seeds per curve (docs/learning.md, "Parameterisations, traces and starts"):
# - the parameterisations: --policy spline, base-waveforms, fourier:3, fourier:5, all from the
#   sine (the Fourier series of the square rings past the envelope's |z'| from K = 4 on, so a
#   square start would have every trial rejected);
# - eligibility traces: --trace-decay 0, 0.5, 0.9 (the spline from the square);
# - starts: the spline from square, sine and 5 random W1..W5 (numpy seed 12), seed 1 each,
#   2000 trials.
# Writes OUT/compare_strokes.csv (per run and trial, the mean and sd across seeds of the
# measured reward) and OUT/compare_strokes.png.
# Usage: benchmarks/compare_strokes.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:?usage: compare_strokes.sh BUILD_DIR OUT_DIR}
out=${2:?usage: compare_strokes.sh BUILD_DIR OUT_DIR}
learn="$build/examples/wpg-learn"
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
mkdir -p "$out"
run() {  # run NAME SEED FLAGS...
  local name=$1 seed=$2
  shift 2
  "$learn" --quiet --seed "$seed" "$@" --log "$logs/$name@$seed.csv" 2>/dev/null
}
for seed in $(seq 1 10); do
  run policy=spline "$seed" --init sine &
  run policy=base-waveforms "$seed" --policy base-waveforms --init sine &
  wait
  run policy=fourier:3 "$seed" --policy fourier:3 --init sine &
  run policy=fourier:5 "$seed" --policy fourier:5 --init sine &
  wait
  run trace=0 "$seed" &
  run trace=0.5 "$seed" --trace-decay 0.5 &
  wait
  run trace=0.9 "$seed" --trace-decay 0.9
done
run start=square 1 --trials 2000
run start=sine 1 --init sine --trials 2000
i=0
while read -r w; do
  i=$((i + 1))
  run "start=random$i" 1 --init "$w" --trials 2000
done < <(/usr/bin/python3 -c "
import numpy as np
for w in np.random.default_rng(12).normal(size=(5, 5)): print(','.join(f'{x:.4f}' for x in w))")
/usr/bin/python3 "$(dirname "$0")/plot_compare_strokes.py" "$logs" "$out"
