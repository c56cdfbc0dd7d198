#!/usr/bin/python3
"""numpy references for the time to a +-1 % (95 %) SNR interval on a non-quadratic cost.

The workload of docs/performance.md, "Time to an interval": the quartic
J(w) = |w|^2 + |w|^4 / 4 at w0 = (1, 0, ...) (|grad J| = 3), additive noise of variance
0.3, RMS magnitude 0.8, baseline J(w0), N = 5, shell and Gaussian, 2^20 samples in 64 batches
(16384 per batch, in cache), jackknife over the batches, numpy's PCG64 + ziggurat, one core.

- "plain": benchmarks/snr_reference.py's estimator (draws the noise, no variance reduction);
- "reduced": the same algorithm as wpg::snr::monte_carlo with exact_noise and control_variates
  (docs/snr.md, "Variance reduction"): the noise integrated, 4 (shell) or 15 (Gaussian) control
  variates refitted on every leave-one-batch-out set.

Prints JSON per workload and estimator: samples per CPU second (best of 3), the relative 95 %
half-width reached, and the CPU seconds a +-1 % interval takes at that rate, (hw / 1 %)^2 times
the run's time.
"""
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402

NOISE_VAR = 0.3
MAGNITUDE = 0.8
SAMPLES = 1 << 20
BATCHES = 64
N = 5


def quartic(w):
    w2 = np.einsum("ij,ij->i", w, w)
    return w2 + 0.25 * w2 * w2


def draw(shell, rng, m):
    z = rng.standard_normal((m, N))
    zz = np.einsum("ij,ij->i", z, z)
    if shell:
        scale = MAGNITUDE / np.sqrt(zz)
        z *= scale[:, None]
        zz *= scale * scale
    else:
        z *= MAGNITUDE / np.sqrt(N)
        zz *= MAGNITUDE * MAGNITUDE / N
    return z, zz


def jackknife(values_of, batches):
    """Value from all batches and its jackknife standard error over leave-one-batch-out sets."""
    total = sum(batches[1:], batches[0])
    value = values_of(total)
    loo = np.array([values_of(total - b) for b in batches])
    return value, np.sqrt((len(batches) - 1) / len(batches) * np.sum((loo - loo.mean()) ** 2))


def plain(shell, rng):
    w0 = np.zeros(N)
    w0[0] = 1.0
    b = quartic(w0[None, :])[0]
    sums = []
    for _ in range(BATCHES):
        m = SAMPLES // BATCHES
        z, zz = draw(shell, rng, m)
        y = quartic(z + w0) - b + np.sqrt(NOISE_VAR) * rng.standard_normal(m)
        a2 = z[:, 0] ** 2  # the gradient is along e_1
        y2 = y * y
        sums.append(np.array([y2 @ a2, y2 @ (zz - a2)]))
    return jackknife(lambda s: s[0] / s[1], sums)


def controls(shell, z, zz):
    # wpg::detail::Controls: a = z_par / sqrt(E z_par^2), R = |z|^2 / E|z|^2; the shell's four
    # powers of a, the Gaussian's fifteen a^i R^j with i + 2 j <= 6, each minus its mean.
    a = z[:, 0] / (MAGNITUDE / np.sqrt(N))
    a2 = a * a
    a3 = a2 * a
    a4 = a2 * a2
    h = [a, a3, a2 - 1, a4 - (3 * N / (N + 2) if shell else 3.0)]
    if not shell:
        kappa = (N + 2) / N
        kappa3 = (N + 2) * (N + 4) / N**2
        r = zz / MAGNITUDE**2
        r2 = r * r
        h += [a * r, r - 1, r2 - kappa, a2 * r - kappa, a4 * a, a4 * a2 - 15.0, a3 * r,
              a4 * r - 3 * (N + 4) / N, a * r2, a2 * r2 - kappa3, r2 * r - kappa3]
    return np.array(h)


def reduced(shell, rng):
    w0 = np.zeros(N)
    w0[0] = 1.0
    b = quartic(w0[None, :])[0]
    sums = []
    for _ in range(BATCHES):
        m = SAMPLES // BATCHES
        z, zz = draw(shell, rng, m)
        c = quartic(z + w0) - b
        a2 = z[:, 0] ** 2
        p = zz - a2
        c2 = c * c
        t = np.array([c2 * a2, a2, c2 * p, p])  # targets, exact noise
        h = controls(shell, z, zz)
        k = len(h)
        packed = np.zeros(1 + 4 + k + k * k + k * 4)
        packed[0] = m
        packed[1:5] = t.sum(axis=1)
        packed[5:5 + k] = h.sum(axis=1)
        packed[5 + k:5 + k + k * k] = (h @ h.T).ravel()
        packed[5 + k + k * k:] = (h @ t.T).ravel()
        sums.append(packed)

    def snr(s):
        k = 4 if shell else 15
        n = s[0]
        tbar = s[1:5] / n
        hbar = s[5:5 + k] / n
        cov = s[5 + k:5 + k + k * k].reshape(k, k) / n - np.outer(hbar, hbar)
        cross = s[5 + k + k * k:].reshape(k, 4) / n - np.outer(hbar, tbar)
        t = tbar - np.linalg.solve(cov, cross).T @ hbar
        return (t[0] + NOISE_VAR * t[1]) / (t[2] + NOISE_VAR * t[3])

    return jackknife(snr, sums)


def main():
    rng = np.random.default_rng(1)
    out = {}
    for name, shell in (("shell", True), ("gaussian", False)):
        for estimator in (plain, reduced):
            best = float("inf")
            widths = []
            for _ in range(3):
                c0 = time.process_time()
                value, se = estimator(shell, rng)
                best = min(best, time.process_time() - c0)
                widths.append(1.96 * se / value)
            hw = float(np.median(widths))
            out[f"{estimator.__name__}/{name}/N:{N}"] = {
                "samples_per_cpu_s": SAMPLES / best,
                "relative_half_width": hw,
                "cpu_s_to_1pct": best * (hw / 0.01) ** 2,
                "snr": value,
            }
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
