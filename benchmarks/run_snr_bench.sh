#!/usr/bin/env bash
# Runs bench_snr (C++) and snr_reference.py (numpy) in the same run and prints the table of
# docs/performance.md, "SNR estimators": samples/s, the ratio to numpy, and the fraction of the
# machine's limit (the fused RNG + arithmetic loop) the estimator reaches.
#   benchmarks/run_snr_bench.sh [build-dir]     (default build/release, configured if missing)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DWPG_BUILD_TESTS=OFF \
    -DWPG_BUILD_EXAMPLES=OFF >/dev/null
fi
cmake --build "$build" --target bench_snr >/dev/null
out=$(mktemp -d)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/benchmarks/bench_snr" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_format=json >"$out/cpp.json"
/usr/bin/python3 benchmarks/snr_reference.py >"$out/numpy.json"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out/cpp.json" "$out/numpy.json" <<'PY'
import json, sys
cpp = {b["run_name"]: b for b in json.load(open(sys.argv[1]))["benchmarks"]
       if b.get("aggregate_name") == "median"}
ref = json.load(open(sys.argv[2]))
rate = lambda name: cpp[name]["samples_per_s"] / 1e6
print("| workload | numpy [M/s] | wpg 1 thread [M/s] | wpg 2 threads [M/s] | 2-thread speed-up |"
      " wpg 1 thread / numpy | fused limit [M/s] | wpg / limit | RNG words only [M/s] |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for n in (2, 5):
    for s in ("shell", "gaussian"):
        one = rate(f"MonteCarlo/{s}/N:{n}/threads:1/real_time")
        two = rate(f"MonteCarlo/{s}/N:{n}/threads:2/real_time")
        lim = rate(f"Limit/fused/{s}/N:{n}")
        words = rate(f"Limit/rng_words/N:{n}")
        np_rate = ref[f"{s}/N:{n}"]["samples_per_s"] / 1e6
        print(f"| {s}, N = {n} | {np_rate:.2f} | {one:.1f} | {two:.1f} | {two / one:.2f}x |"
              f" {one / np_rate:.1f}x | {lim:.1f} | {one / lim:.0%} | {words:.0f} |")
PY
