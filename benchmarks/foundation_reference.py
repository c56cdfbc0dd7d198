#!/usr/bin/env python3
"""numpy/scipy reference for benchmarks/bench_foundation.cpp: what a user would otherwise write.

Prints JSON with per-item CPU times in nanoseconds (process time, robust to other load). Run with Debian's interpreter:
    /usr/bin/python3 benchmarks/foundation_reference.py
"""
import json
import time

import numpy as np
from scipy.interpolate import CubicSpline


def per_item_ns(fn, items, repeats=5):
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        fn()
        best = min(best, time.process_time() - start)
    return best / items * 1e9


def main():
    rng = np.random.default_rng(1)
    n, batch = 5, 1_000_000

    def shell_batch():
        g = rng.standard_normal((batch, n))
        return 0.1 * g / np.linalg.norm(g, axis=1, keepdims=True)

    def gaussian_batch():
        return 0.1 * rng.standard_normal((batch, n))

    def shell_single():
        for _ in range(20000):
            g = rng.standard_normal(n)
            g *= 0.1 / np.linalg.norm(g)

    def ask_tell_loop():
        w = np.ones(n)
        b = None
        for _ in range(20000):
            g = rng.standard_normal(n)
            z = 0.1 * g / np.linalg.norm(g)
            j = float((w + z) @ (w + z))
            b = j if b is None else 0.2 * j + 0.8 * b
            w -= 1e-3 * (j - b) * z
            w *= 2.0 / np.linalg.norm(w)

    t_knots = np.linspace(0.0, 1.0, 13)
    y = np.sin(2 * np.pi * t_knots)
    y[-1] = y[0]
    times = np.arange(1000) * 1e-3

    def spline_fit():
        for _ in range(2000):
            CubicSpline(t_knots, y, bc_type="periodic")

    spline = CubicSpline(t_knots, y, bc_type="periodic")
    derivative = spline.derivative()

    def spline_eval():
        for _ in range(200):
            spline(times) + derivative(times)

    print(json.dumps({
        "shell_draw_batched_ns": per_item_ns(shell_batch, batch),
        "gaussian_draw_batched_ns": per_item_ns(gaussian_batch, batch),
        "shell_draw_single_ns": per_item_ns(shell_single, 20000),
        "ask_tell_ns": per_item_ns(ask_tell_loop, 20000),
        "spline_fit_ns": per_item_ns(spline_fit, 2000),
        "spline_eval_ns": per_item_ns(spline_eval, 200 * 1000),
    }, indent=2))


if __name__ == "__main__":
    main()
