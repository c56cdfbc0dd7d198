#!/usr/bin/env bash
# The main job: builds wpg (release preset) and learns the heave stroke on the simulated plate
# with wpg-learn's defaults (the paper's final configuration), writing the trial log, the
# checkpoint and the plots into out/demo/. Extra arguments go to wpg-learn (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target wpg-learn
./build/release/examples/wpg-learn --log out/demo/log.csv --plot out/demo --overwrite "$@"
