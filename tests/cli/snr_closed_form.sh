#!/usr/bin/env bash
# The closed-form column of `wpg-snr-curves --csv` against an independent evaluation of the
# defining expectations by exact Gauss quadrature (tests/reference/snr_closed_form_reference.py),
# to 1e-12 relative: the Fig. 4 defaults, and N = 5 on a concave bowl with a baseline error.
# Usage: snr_closed_form.sh PATH/TO/wpg-snr-curves
set -euo pipefail
tool="$1"
here="$(dirname "$0")"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
reference() { /usr/bin/python3 "$here/../reference/snr_closed_form_reference.py" "$@"; }
"$tool" --samples 256 --threads 1 --csv "$dir/fig4.csv"
reference 2 2 0 "$dir/fig4.csv"
# w0 = e_1 on the bowl with Hessian h I: |grad J| = |h|.
"$tool" --dim 5 --hessian -1.5 --baseline-error 0.4 --noise-vars 0,0.7 --magnitude-min 0.01 \
  --magnitude-max 10 --steps 20 --samples 256 --threads 1 --csv "$dir/concave.csv"
reference -1.5 1.5 0.4 "$dir/concave.csv"
