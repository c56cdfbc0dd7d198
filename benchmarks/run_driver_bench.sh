#!/usr/bin/env bash
# Runs bench_driver and its Python loopback reference in the same session and prints the ratio of
# the command round trips. Usage: benchmarks/run_driver_bench.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR}
here="$(cd "$(dirname "$0")" && pwd)"
out=$("$build/benchmarks/bench_driver" --benchmark_min_time=1)
echo "$out"
ref=$(/usr/bin/python3 "$here/driver_reference.py" --seconds 2)
echo "$ref"
ours=$(echo "$out" | awk '/^CommandRoundTrip/ {print $2}')
theirs=$(echo "$ref" | awk '{print $4}')
awk -v a="$ours" -v b="$theirs" 'BEGIN {printf "command round trip: driver %.1f us / python ping-pong %.1f us = %.2f\n", a, b, a / b}'
