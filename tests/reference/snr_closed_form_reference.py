#!/usr/bin/python3
"""Checks the snr_analytic column of a wpg-snr-curves CSV against an independent evaluation.

    /usr/bin/python3 tests/reference/snr_closed_form_reference.py CURVATURE GRAD_NORM \
        BASELINE_ERROR OUT.csv

Independent of wpg's formulas (docs/snr.md): the SNR of paper eq. (5) is the ratio of the two
defining expectations E[(c^2 + sigma_v^2) z_par^2] / E[(c^2 + sigma_v^2) |z_perp|^2], with
c = G z_par + e + (h/2)|z|^2, integrated by Gauss quadrature that is exact for these
polynomials: for the shell z = r u, u_1 = t has density (1 - t^2)^((N-3)/2) on [-1, 1]
(Gauss-Jacobi); for the Gaussian, z_par ~ N(0, sigma^2) (Gauss-Hermite) and
|z_perp|^2 = sigma^2 chi^2_(N-1) (generalised Gauss-Laguerre), independent. Fails (exit 1)
unless every row agrees to 1e-12 relative.
"""
import csv
import sys

import numpy as np
from scipy.special import roots_genlaguerre, roots_hermitenorm, roots_jacobi

TOLERANCE = 1e-12
NODES = 12  # exact for polynomials of degree <= 23; the integrands have degree <= 6 in z


def shell_snr(n, r, h, g, e, noise_var):
    t, w = roots_jacobi(NODES, (n - 3) / 2, (n - 3) / 2)
    w = w / w.sum()
    c = g * r * t + e + 0.5 * h * r * r
    power = c * c + noise_var
    return (w @ (power * r * r * t * t)) / (w @ (power * r * r * (1 - t * t)))


def gaussian_snr(n, sigma, h, g, e, noise_var):
    x, wx = roots_hermitenorm(NODES)  # weight exp(-x^2/2)
    wx = wx / wx.sum()
    k = n - 1
    y, wy = roots_genlaguerre(NODES, k / 2 - 1)  # weight y^(k/2-1) exp(-y): chi^2_k = 2 y
    wy = wy / wy.sum()
    a = sigma * x[:, None]
    perp = sigma * sigma * 2 * y[None, :]
    c = g * a + e + 0.5 * h * (a * a + perp)
    power = c * c + noise_var
    weights = wx[:, None] * wy[None, :]
    return np.sum(weights * power * a * a) / np.sum(weights * power * perp)


def main(curvature, grad_norm, baseline_error, path):
    worst = 0.0
    rows = 0
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            n, m, nv = int(row["dim"]), float(row["magnitude"]), float(row["noise_var"])
            if row["sampler"] == "shell":
                ref = shell_snr(n, m, curvature, grad_norm, baseline_error, nv)
            else:
                ref = gaussian_snr(n, m / np.sqrt(n), curvature, grad_norm, baseline_error, nv)
            err = abs(float(row["snr_analytic"]) - ref) / abs(ref)
            worst = max(worst, err)
            rows += 1
            if err > TOLERANCE:
                print(f"FAIL: {row['sampler']} N={n} m={m} noise_var={nv}: "
                      f"{row['snr_analytic']} against {ref!r} ({err:.2e} relative)")
    print(f"{rows} rows, largest relative difference {worst:.2e} (tolerance {TOLERANCE:g})")
    return 0 if rows > 0 and worst <= TOLERANCE else 1


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    sys.exit(main(float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]))
