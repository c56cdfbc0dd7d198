#!/usr/bin/env bash
# The shell-vs-Gaussian table of docs/snr.md: wpg-snr-curves at chosen magnitudes (Fig. 4 bowl,
# Hessian 2 I, w0 = e_1 so |grad J| = 2): a small one, the Gaussian's optimum, the crossover
# m_c, the shell's optimum r* and a large one, for N = 2, 5 and noise variances 0.13, 0.65.
#   benchmarks/snr_compare.sh BUILD_DIR > docs/figures/snr_shell_vs_gaussian.csv
set -euo pipefail
curves="$1/benchmarks/wpg-snr-curves"
echo "sampler,dim,noise_var,magnitude,snr_mc,snr_mc_low,snr_mc_high,snr_analytic,samples"
for n in 2 5; do
  for nv in 0.13 0.65; do
    # r*^2 = 2 s/h, m_g*^2 = N 2 s/(h sqrt((N+2)(N+4))), m_c = r* (N/(2(N+2)))^(1/4); h = 2
    for m in $(/usr/bin/python3 -c "
import math
n, s = $n, math.sqrt($nv)
r = math.sqrt(s)
g = math.sqrt(n * s / math.sqrt((n + 2) * (n + 4)))
c = r * (n / (2 * (n + 2))) ** 0.25
print(*('%.4f' % x for x in (0.2, g, c, r, 1.5)))"); do
      "$curves" --dim "$n" --noise-vars "$nv" --magnitude-min "$m" --steps 1 --samples 4000000 \
        --seed 77 --kernel portable | tail -n +2
    done
  done
done
