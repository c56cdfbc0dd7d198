#!/usr/bin/env bash
# Regenerates every figure and figure CSV in docs/figures/ from the checked-in benchmarks and
# plot scripts (Release build). Takes a few minutes on 2 cores; each step says what it does.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target wpg-snr-curves reward_signals mock_plate_figures \
  mock_plate_optimum learning_curves stroke_waveforms wpg-learn
bin=build/release/benchmarks
out=docs/figures
py=/usr/bin/python3
step() { echo "make-figures: $*" >&2; }  # one line per step; the tools show their own progress

# Paper Fig. 4: SNR against sampling magnitude (docs/snr.md).
step "1/5 SNR against sampling magnitude (paper Fig. 4)"
"$bin/wpg-snr-curves" --csv "$out/snr_vs_magnitude.csv"
$py benchmarks/plot_snr.py "$out/snr_vs_magnitude.csv" "$out/snr_vs_magnitude.png"
bash benchmarks/snr_compare.sh build/release >"$out/snr_shell_vs_gaussian.csv"

# The reward's signals and filter response (docs/reward.md).
step "2/5 the reward signals and filter"
"$bin/reward_signals" --out "$out"
$py benchmarks/plot_reward.py "$out"

# MockPlate: Figs. 2 and 8 analogues and the optimum stroke (docs/mock-plate.md).
step "3/5 MockPlate (paper Figs. 2 and 8) and its optimum stroke"
"$bin/mock_plate_figures" --out "$out"
"$bin/mock_plate_optimum" --out "$out/mock_plate_optimum.csv"
$py benchmarks/plot_mock_plate.py "$out"

# Learning: Figs. 5, 6 and 7 analogues (docs/learning.md).
step "4/5 learning curves (paper Figs. 5-7)"
"$bin/learning_curves" --figure all --seeds 10 --out "$out"

# The stroke's knots and the --init presets, paper Fig. 3 (docs/guide.md); the README figure: a
# default wpg-learn run's log (its SHA-256 is the one tests/cli/wpg_learn.sh checks) and its stroke
# after a few trials. plot_learning.py below draws stroke_knots.png and readme_learning.png.
step "5/5 the stroke knots (paper Fig. 3) and the README figure"
"$bin/stroke_waveforms" --out "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
build/release/examples/wpg-learn --quiet --overwrite --log "$out/readme_learning_log.csv" \
  --checkpoint "$scratch/log.ckpt"
"$bin/stroke_waveforms" --log "$out/readme_learning_log.csv" --trials 0,25,50,100,400 \
  --csv "$out/readme_learning_waveforms.csv"
$py benchmarks/plot_learning.py "$out"

# Honest convergence (docs/learning.md, "The SNR-tuned radius"): the radius against trials and the
# measured, evaluated and true reward against trials, fixed 10 % against --radius auto, seed 1
# (about 10 s: --truth costs 16 simulated periods per row).
step "6 the radius and the measured, evaluated and true reward (--radius auto)"
for run in "fixed:--radius 0.1" "auto:--radius auto"; do
  # shellcheck disable=SC2086 # the flags are meant to split
  build/release/examples/wpg-learn --quiet --overwrite --truth --eval-every 10 ${run#*:} \
    --log "$scratch/${run%%:*}.csv" --checkpoint "$scratch/${run%%:*}.ckpt"
done
$py benchmarks/plot_convergence.py "$out" "fixed 10 %=$scratch/fixed.csv" \
  "--radius auto=$scratch/auto.csv"
echo "figures regenerated in $out/"
