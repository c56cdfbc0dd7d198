#!/usr/bin/env bash
# The main job: builds wpg (release preset) and learns a stroke, writing the trial log and the
# plots into out/demo/. Extra arguments go to the learner (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target wpg-stroke-surrogate
./build/release/examples/wpg-stroke-surrogate --out out/demo "$@"
gnuplot -e "dir='out/demo'" scripts/plot_demo.gp
echo "plots: out/demo/learning_curve.png out/demo/waveforms.png"
