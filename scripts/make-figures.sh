#!/usr/bin/env bash
# Regenerates every figure and figure CSV in docs/figures/ from the checked-in benchmarks and
# plot scripts (Release build). Takes a few minutes on 2 cores; each step says what it does.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target wpg-snr-curves reward_signals mock_plate_figures \
  mock_plate_optimum learning_curves stroke_waveforms wpg-learn stroke_optimum
bin=build/release/benchmarks
out=docs/figures
py=/usr/bin/python3
step() { echo "make-figures: $*" >&2; }  # one line per step; the tools show their own progress

# Paper Fig. 4: SNR against sampling magnitude (docs/snr.md).
step "1/11 SNR against sampling magnitude (paper Fig. 4)"
# One pass per sampler (common random numbers, exact noise): under 0.5 s CPU. The portable
# kernel, so that the figure is the same on every CPU (docs/snr.md, "Kernels").
"$bin/wpg-snr-curves" --exact-noise --common-random-numbers --kernel portable \
  --csv "$out/snr_vs_magnitude.csv"
$py benchmarks/plot_snr.py "$out/snr_vs_magnitude.csv" "$out/snr_vs_magnitude.png"
bash benchmarks/snr_compare.sh build/release >"$out/snr_shell_vs_gaussian.csv"

# The reward's signals and filter response (docs/reward.md).
step "2/11 the reward signals and filter"
"$bin/reward_signals" --out "$out"
$py benchmarks/plot_reward.py "$out"

# MockPlate: Figs. 2 and 8 analogues and the optimum stroke (docs/mock-plate.md).
step "3/11 MockPlate (paper Figs. 2 and 8) and its optimum stroke"
"$bin/mock_plate_figures" --out "$out"
"$bin/mock_plate_optimum" --out "$out/mock_plate_optimum.csv"
$py benchmarks/plot_mock_plate.py "$out"

# Learning: Figs. 5, 6 and 7 analogues (docs/learning.md).
step "4/11 learning curves (paper Figs. 5-7)"
"$bin/learning_curves" --figure all --seeds 10 --out "$out"

# The stroke's knots and the --init presets, paper Fig. 3 (docs/guide.md); the README figure: a
# default wpg-learn run's log (its SHA-256 is the one tests/cli/wpg_learn.sh checks) and its stroke
# after a few trials. plot_learning.py below draws stroke_knots.png and readme_learning.png.
step "5/11 the stroke knots (paper Fig. 3) and the README figure"
"$bin/stroke_waveforms" --out "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
build/release/examples/wpg-learn --quiet --overwrite --log "$out/readme_learning_log.csv" \
  --checkpoint "$scratch/log.ckpt"
"$bin/stroke_waveforms" --log "$out/readme_learning_log.csv" --trials 0,25,50,100,400 \
  --csv "$out/readme_learning_waveforms.csv"
$py benchmarks/plot_learning.py "$out"
# Learning the period and the amplitude with the shape, paper sec. 6.1 (docs/learning.md): 10
# wpg-learn runs of 400 trials, about 5 s.
step "6/11 learning T and A with the shape (paper sec. 6.1)"
bash benchmarks/learn_timing.sh build/release "$out"
# Parameterisations, eligibility traces and starts, paper secs. 6.1 and 6.3 (docs/learning.md):
# 82 wpg-learn runs, about 1 min.
step "7/11 parameterisations, traces and starts (paper secs. 6.1, 6.3)"
bash benchmarks/compare_strokes.sh build/release "$out"
# Fig. 5 at the paper's evaluation length, 40 recorded + 20 settling periods (docs/learning.md):
# about 4 min.
step "8/11 Fig. 5 at 40 + 20 periods"
bash benchmarks/fig5_long.sh build/release "$out"
# The best reward of each stroke parameterisation on the noise-free MockPlate (docs/learning.md):
# a few seconds.
step "9/11 the best stroke of each parameterisation"
"$bin/stroke_optimum" --out "$out/stroke_optimum.csv"
$py benchmarks/plot_stroke_optimum.py "$out/stroke_optimum.csv" "$out/stroke_optimum.png"

# Paper Fig. 4 again, from Python (examples/python/fig4_curves.py, docs/python.md): the package's
# closed forms and snr.monte_carlo with a batched numpy cost; about 3 s of CPU.
step "10/11 Fig. 4 again, from Python"
cmake --preset release -DWPG_BUILD_PYTHON=ON >/dev/null
cmake --build --preset release --target _wpg
PYTHONPATH=build/release/python $py examples/python/fig4_curves.py "$out/python_fig4.png"

# Honest convergence (docs/learning.md, "The SNR-tuned radius"): the radius against trials and the
# measured, evaluated and true reward against trials, fixed 10 % against --radius auto, seed 1
# (about 10 s: --truth costs 16 simulated periods per row).
step "11/11 the radius and the measured, evaluated and true reward (--radius auto)"
for run in "fixed:--radius 0.1" "auto:--radius auto"; do
  # shellcheck disable=SC2086 # the flags are meant to split
  build/release/examples/wpg-learn --quiet --overwrite --truth --eval-every 10 ${run#*:} \
    --log "$scratch/${run%%:*}.csv" --checkpoint "$scratch/${run%%:*}.ckpt"
done
$py benchmarks/plot_convergence.py "$out" "fixed 10 %=$scratch/fixed.csv" \
  "--radius auto=$scratch/auto.csv"
echo "figures regenerated in $out/"
