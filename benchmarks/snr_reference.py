#!/usr/bin/python3
"""Vectorised numpy reference of wpg::snr::monte_carlo, timed on one core.

Same estimator and workload as benchmarks/bench_snr.cpp: the bowl J(w) = |w|^2 (Hessian 2 I) at
w0 = (1, 0, ...), additive noise of variance 0.3, RMS magnitude 0.8, baseline J(w0), 2^20
samples in 64 batches, jackknife over the batch sums. numpy works batch by batch (16384 samples,
which keeps the arrays in cache) and draws with its default PCG64 + ziggurat generator.
Prints JSON: samples per wall-clock and per CPU second (best of 5) and the SNR for shell and Gaussian, N = 2 and 5.
"""
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core, as the C++ single-thread run
os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402

CURVATURE = 2.0
NOISE_STD = np.sqrt(0.3)
MAGNITUDE = 0.8
SAMPLES = 1 << 20
BATCHES = 64


def monte_carlo(shell, n, rng, samples=SAMPLES, batches=BATCHES):
    w0 = np.zeros(n)
    w0[0] = 1.0
    g = CURVATURE * w0
    u = g / np.linalg.norm(g)
    b = 0.5 * CURVATURE * (w0 @ w0)
    sizes = np.full(batches, samples // batches)
    sizes[: samples % batches] += 1
    par = np.empty(batches)
    perp = np.empty(batches)
    mean = np.empty((batches, n))
    for k, m in enumerate(sizes):
        z = rng.standard_normal((m, n))
        zz = np.einsum("ij,ij->i", z, z)
        if shell:
            scale = MAGNITUDE / np.sqrt(zz)
            z *= scale[:, None]
            zz *= scale * scale
        else:
            z *= MAGNITUDE / np.sqrt(n)
            zz *= MAGNITUDE * MAGNITUDE / n
        w = z + w0
        y = 0.5 * CURVATURE * np.einsum("ij,ij->i", w, w) - b + NOISE_STD * rng.standard_normal(m)
        along = z @ u
        y2 = y * y
        a2 = along * along
        par[k] = y2 @ a2
        perp[k] = y2 @ (zz - a2)
        mean[k] = y @ z
    snr = par.sum() / perp.sum()
    # jackknife over the batches, as the C++ estimator
    count = sizes.sum()
    loo = (par.sum() - par) / (perp.sum() - perp)
    se = np.sqrt((batches - 1) / batches * np.sum((loo - loo.mean()) ** 2))
    _ = mean.sum(axis=0) / count  # the mean update, for the about-mean SNR (same work as C++)
    return snr, se


def main():
    rng = np.random.default_rng(1)
    out = {}
    for n in (2, 5):
        for name, shell in (("shell", True), ("gaussian", False)):
            monte_carlo(shell, n, rng, samples=1 << 16)  # warm-up
            best_wall = best_cpu = float("inf")
            for _ in range(5):
                t0, c0 = time.perf_counter(), time.process_time()
                snr, se = monte_carlo(shell, n, rng)
                best_wall = min(best_wall, time.perf_counter() - t0)
                best_cpu = min(best_cpu, time.process_time() - c0)
            out[f"{name}/N:{n}"] = {"samples_per_s": SAMPLES / best_wall,
                                    "samples_per_cpu_s": SAMPLES / best_cpu,
                                    "snr": snr, "snr_se": se}
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
