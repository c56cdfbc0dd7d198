#!/usr/bin/env bash
# Installs the Debian packages wpg's build, tests, benchmarks and plots need. Idempotent: it runs
# apt-get (update once, then install) only when something is missing.
set -euo pipefail

packages=(
  cmake ninja-build g++ clang libclang-rt-14-dev clang-format
  libeigen3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox python3-numpy python3-scipy python3-matplotlib
  python3-cmaes
  hyperfine bc
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  pybind11-dev python3-dev python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
