#!/usr/bin/env bash
# Builds wpg with a CMake preset (default: dev, warnings as errors) and runs the whole test suite.
# Usage: bash scripts/run-tests.sh [dev|asan|release]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-dev}"
bash scripts/setup.sh
cmake --preset "$preset"
cmake --build --preset "$preset" --parallel "$(nproc)"
ctest --preset "$preset" -j2
