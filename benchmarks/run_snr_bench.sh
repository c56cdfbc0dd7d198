#!/usr/bin/env bash
# Runs bench_snr (C++) and snr_reference.py (numpy) in the same run and prints the table of
# docs/performance.md, "SNR estimators": samples/s, the ratio to numpy, the fraction of the
# machine's limit (the fused RNG + arithmetic loop) the estimator reaches, and the bound that the
# SIMD normal floor (Limit/simd_normals) puts on any estimator: N + 1 normals per sample and
# nothing else.
#   benchmarks/run_snr_bench.sh [build-dir]     (default build/release, configured if missing)
# The floor is lowest with AVX2/AVX-512, so run it on a -march=native build as well:
#   cmake -S . -B build/native -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS=-march=native \
#     -DWPG_BUILD_TESTS=OFF -DWPG_BUILD_EXAMPLES=OFF && benchmarks/run_snr_bench.sh build/native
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
# Each C++ table right before its numpy reference, so that a ratio compares minutes of the same
# machine (a shared host's speed drifts by 2x within minutes).
bench() {
  "$build/benchmarks/bench_snr" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_format=json --benchmark_filter="$1" >"$2"
}
bench '^(MonteCarlo|Limit)/' "$out/cpp.json"
/usr/bin/python3 benchmarks/snr_reference.py >"$out/numpy.json"
bench '^Quartic/' "$out/cpp_interval.json"
/usr/bin/python3 benchmarks/snr_interval_reference.py >"$out/interval.json"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out/cpp.json" "$out/numpy.json" "$out/interval.json" "$out/cpp_interval.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"] + json.load(open(sys.argv[4]))["benchmarks"]
cpp = {b["run_name"]: b for b in runs if b.get("aggregate_name") == "median"}
ref = json.load(open(sys.argv[2]))
interval = json.load(open(sys.argv[3]))
samples = 1 << 20  # per benchmark iteration (bench_snr.cpp, kSamples)
scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}
def rate(name, clock):  # M samples/s from the median time of one iteration
    b = cpp[name]
    return samples / (b[clock] * scale[b["time_unit"]]) / 1e6
print("1 thread and numpy: per CPU second (robust to load); 2 threads: per wall-clock second.")
simd = cpp["Limit/simd_normals"]  # normals/s of the SIMD floor (common path only)
simd_rate = (1 << 22) / (simd["cpu_time"] * scale[simd["time_unit"]]) / 1e6
print(f"SIMD normal floor: {simd_rate:.0f} M normals/s ({1e3 / simd_rate:.2f} ns each)")
print("| workload | numpy [M/s] | wpg 1 thread [M/s] | wpg / numpy | wpg 2 threads [M/s] |"
      " 2 threads / 1 (wall) | fused limit [M/s] | wpg / limit | RNG words only [M/s] |"
      " SIMD normals bound [M/s] | bound / numpy |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for n in (2, 5):
    for s in ("shell", "gaussian"):
        one = f"MonteCarlo/{s}/N:{n}/threads:1/real_time"
        two = f"MonteCarlo/{s}/N:{n}/threads:2/real_time"
        one_cpu = rate(one, "cpu_time")
        speedup = rate(two, "real_time") / rate(one, "real_time")
        lim = rate(f"Limit/fused/{s}/N:{n}", "cpu_time")
        words = rate(f"Limit/rng_words/N:{n}", "cpu_time")
        np_rate = ref[f"{s}/N:{n}"]["samples_per_cpu_s"] / 1e6
        bound = simd_rate / (n + 1)  # N + 1 normals per sample, nothing else
        print(f"| {s}, N = {n} | {np_rate:.2f} | {one_cpu:.1f} | {one_cpu / np_rate:.1f}x |"
              f" {rate(two, 'real_time'):.1f} | {speedup:.2f}x | {lim:.1f} | {one_cpu / lim:.0%} |"
              f" {words:.0f} | {bound:.0f} | {bound / np_rate:.1f}x |")
print()
print("Time to a +-1 % (95 %) interval, quartic, N = 5, one core (CPU time; (hw / 1 %)^2 x the"
      " run's time), and throughput of the same algorithm (exact noise + control variates):")
kernel = "avx512" if cpp["Quartic/reduced/shell/N:5/threads:1/real_time"]["avx512"] else "portable"
print(f"The default kernel here: {kernel}; the portable kernel's same-algorithm ratio beside it.")
print("| workload | numpy plain: hw, s to 1 % | wpg reduced: hw, s to 1 % | time ratio |"
      " numpy reduced [M/s] | wpg reduced 1 thread [M/s] | same-algorithm ratio |"
      " portable kernel [M/s] | portable ratio | wpg 2 threads / 1 (wall) |")
print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
for s in ("shell", "gaussian"):
    one = cpp[f"Quartic/reduced/{s}/N:5/threads:1/real_time"]
    two = cpp[f"Quartic/reduced/{s}/N:5/threads:2/real_time"]
    cpu_s = one["cpu_time"] * scale[one["time_unit"]]
    hw = one["relative_half_width"]
    to_1pct = cpu_s * (hw / 0.01) ** 2
    plain = interval[f"plain/{s}/N:5"]
    same = interval[f"reduced/{s}/N:5"]
    rate1 = samples / cpu_s / 1e6
    portable = rate(f"Quartic/reduced/{s}/N:5/portable/threads:1/real_time", "cpu_time")
    numpy_rate = same["samples_per_cpu_s"] / 1e6
    speedup = one["real_time"] / two["real_time"]
    print(f"| {s}, N = 5 | {plain['relative_half_width']:.2%}, {plain['cpu_s_to_1pct']:.3g} s |"
          f" {hw:.3%}, {to_1pct:.3g} s | {plain['cpu_s_to_1pct'] / to_1pct:.0f}x |"
          f" {numpy_rate:.2f} | {rate1:.1f} | {rate1 / numpy_rate:.1f}x |"
          f" {portable:.1f} | {portable / numpy_rate:.1f}x | {speedup:.2f}x |")
PY
