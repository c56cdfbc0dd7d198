#!/usr/bin/env bash
# The Python package's overheads against the C++ figures of the same run (docs/performance.md,
# "Python"): builds the release package and bench_foundation, bench_learner, then runs
# benchmarks/bench_python.py with Debian's python. About 2 minutes of build, 1 minute of running.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release -DWPG_BUILD_PYTHON=ON >/dev/null
cmake --build build/release --target _wpg bench_foundation bench_learner >/dev/null
PYTHONPATH=build/release/python /usr/bin/python3 benchmarks/bench_python.py \
  build/release/benchmarks/bench_foundation build/release/benchmarks/bench_learner
