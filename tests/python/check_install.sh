#!/usr/bin/env bash
# `cmake --install BUILD --component python` into DESTDIR=WORK, then Debian's python imports the
# installed package (and not the build tree's) and runs a short learning loop with it.
# Usage: check_install.sh CMAKE BUILD PYTHON SITE_DIR WORK
set -euo pipefail
cmake=$1 build=$2 python=$3 site=$4 work=$5
rm -rf "$work"
DESTDIR="$work" "$cmake" --install "$build" --component python >/dev/null
[ -f "$work$site/wpg/__init__.py" ] || { echo "no $site/wpg/__init__.py installed" >&2; exit 1; }
cd "$work"
env -u PYTHONPATH PYTHONPATH="$work$site" "$python" - "$work$site" <<'PY'
import sys
import wpg
assert wpg.__file__.startswith(sys.argv[1]), wpg.__file__
plate = wpg.MockPlate(wpg.MockPlateParams(seed=1))
w0 = wpg.SymmetricStroke.square()
learner = wpg.Learner(plate, wpg.SymmetricStroke(), wpg.StrokeLearningParams().shell_optimizer(w0),
                      wpg.LearnerParams(trials=5, durable=False))
assert learner.run().ok == 5
from wpg.snr import noiseless_first_order_snr
assert noiseless_first_order_snr(4) == 1.0
print("python.install: imported", wpg.__file__)
PY
