#!/usr/bin/env bash
# Runs the foundation microbenchmarks and the numpy reference in the same run, then prints the
# per-item CPU times (robust to other load on the machine) and the ratios that
# docs/performance.md reports.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release --target bench_foundation >/dev/null
out=$(mktemp -d)
./build/release/benchmarks/bench_foundation --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_format=json >"$out/cpp.json"
/usr/bin/python3 benchmarks/foundation_reference.py >"$out/numpy.json"
/usr/bin/python3 - "$out/cpp.json" "$out/numpy.json" <<'PY'
import json, sys
cpp = {b["run_name"]: b["cpu_time"] for b in json.load(open(sys.argv[1]))["benchmarks"]
       if b.get("aggregate_name") == "median"}
ref = json.load(open(sys.argv[2]))
rows = [
    ("shell draw, N=5", cpp["BM_ShellDraw5"], ref["shell_draw_batched_ns"], "batched 1e6 x 5"),
    ("Gaussian draw, N=5", cpp["BM_GaussianDraw5"], ref["gaussian_draw_batched_ns"], "batched 1e6 x 5"),
    ("ask+tell, shell, N=5", cpp["BM_AskTellShell5"], ref["ask_tell_ns"], "python loop"),
    ("ask+tell, Gaussian, N=5", cpp["BM_AskTellGaussian5"], ref["ask_tell_ns"], "python loop (shell)"),
    ("stroke waveform (fit + exact peak)", cpp["BM_StrokeWaveform"], ref["spline_fit_ns"], "scipy fit only"),
    ("spline z(t) + z'(t), per time", cpp["BM_SplineEvaluate1000"] / 1000, ref["spline_eval_ns"], "vectorised 1000 times"),
]
print("| operation | wpg [ns] | numpy/scipy [ns] | numpy form | speed-up |")
print("|---|---:|---:|---|---:|")
for name, c, r, form in rows:
    print(f"| {name} | {c:.1f} | {r:.1f} | {form} | {r / c:.0f}x |")
PY
