#!/usr/bin/python3
"""The exact SNR (paper eq. (5)) on the quartic of docs/snr.md, for tests/test_snr_monte_carlo.cpp.

    /usr/bin/python3 tests/reference/snr_quartic_reference.py

J(w) = |w|^2 + |w|^4 / 4 at w0 = e_1 (|grad J| = 3, J(w0) = 5/4 = b), N = 5, additive noise of
variance 0.3, RMS magnitude 0.8, and the Gaussian's grid of the sweep test (RMS magnitudes 0.3, 0.8
x noise variances 0, 0.5). c = J(w0 + z) - b depends on z only through z_par and
|z_perp|^2, and is a polynomial in them, so Gauss quadrature is exact: Gauss-Jacobi over
u_1 = t (density (1 - t^2)^((N-3)/2)) for the shell z = r u, Gauss-Hermite over z_par and
generalised Gauss-Laguerre over |z_perp|^2 = sigma^2 chi^2_(N-1) for the Gaussian.
"""
import numpy as np
from scipy.special import roots_genlaguerre, roots_hermitenorm, roots_jacobi

N = 5
NOISE_VAR = 0.3
MAGNITUDE = 0.8
NODES = 20


def cost_offset(a, perp):
    w2 = 1.0 + 2.0 * a + a * a + perp  # |e_1 + z|^2
    return w2 + 0.25 * w2 * w2 - 1.25


def snr(a, perp, weights, noise_var=NOISE_VAR):
    c = cost_offset(a, perp)
    power = c * c + noise_var
    return np.sum(weights * power * a * a) / np.sum(weights * power * perp)


def gaussian_snr(magnitude, noise_var):
    sigma = magnitude / np.sqrt(N)
    x, wx = roots_hermitenorm(NODES)
    y, wy = roots_genlaguerre(NODES, (N - 1) / 2 - 1)
    a = sigma * x[:, None]
    perp = sigma * sigma * 2.0 * y[None, :]
    weights = (wx / wx.sum())[:, None] * (wy / wy.sum())[None, :]
    return snr(a, perp, weights, noise_var)


def main():
    t, w = roots_jacobi(NODES, (N - 3) / 2, (N - 3) / 2)
    r = MAGNITUDE
    print(f"constexpr double kQuarticShellSnr = {snr(r * t, r * r * (1 - t * t), w / w.sum())!r};")
    print(f"constexpr double kQuarticGaussianSnr = {gaussian_snr(MAGNITUDE, NOISE_VAR)!r};")
    rows = ", ".join("{" + ", ".join(repr(gaussian_snr(m, v)) for v in (0.0, 0.5)) + "}"
                     for m in (0.3, 0.8))
    print(f"constexpr double kQuarticGaussianGrid[2][2] = {{{rows}}};  // magnitude x noise")


if __name__ == "__main__":
    main()
