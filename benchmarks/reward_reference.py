#!/usr/bin/python3
"""The reward of one trial in numpy/scipy, timed against benchmarks/bench_reward.cpp.

The same computation as wpg::CostOfTransport with its defaults (docs/reward.md) on the same
deterministic record as bench_reward.cpp: a 1-second, 1 kHz one-flap trial (and 10 seconds):

  zero-phase order-4 20 Hz Butterworth (scipy.signal.filtfilt, odd padding of 300 samples),
  ż and ẋ by second-order differences (numpy.gradient, edge_order=2),
  tare = mean force over the whole periods, E = ∫|F ż| dt, d = r ∫ẋ dt (periodic trapezoidal
  rule: the record holds exactly K T f_s samples), reward = m g d / E.

Usage (Debian's python3-numpy and python3-scipy):
  /usr/bin/python3 benchmarks/reward_reference.py [--bench build/release/benchmarks/bench_reward]

With --bench it also runs the C++ benchmark in the same session, checks that both compute the
same reward, and prints the time ratio numpy / C++. Both sides report CPU time per call, the
minimum over 7 repetitions.
"""
import argparse
import json
import math
import subprocess
import time
import timeit

import numpy as np
import scipy
import scipy.signal as ss

FS = 1000.0
MASS_KG = 0.515
GRAVITY = 9.80665
LEVER_M = 0.36
ORDER = 4
CUTOFF_HZ = 20.0
PAD = math.ceil(6.0 * FS / CUTOFF_HZ)


def one_flap_record(periods):
    """The record of bench_reward.cpp (quantised encoders, tones standing in for noise)."""
    t = np.arange(1000 * periods) / FS
    w = 2.0 * np.pi
    zq = 1e-5
    xq = 2.0 * np.pi / 4096.0
    z = zq * np.round(0.05 * np.sin(w * t) / zq)
    x = xq * np.round((1.5 * t + 0.1 * np.sin(w * t)) / xq)
    f = (5.0 * 0.05 * w * np.cos(w * t) + 5.0 + 0.05 * np.sin(2 * np.pi * 173.3 * t)
         + 0.03 * np.sin(2 * np.pi * 311.7 * t))
    return z, x, f


B, A = ss.butter(ORDER, CUTOFF_HZ, fs=FS)  # designed once, as in CostOfTransport


def reward(z, x, f, period_s=1.0):
    n = z.size
    dt = 1.0 / FS
    pad = min(PAD, n - 1)
    zf, xf, ff = ss.filtfilt(B, A, np.vstack((z, x, f)), axis=1, padlen=pad)
    zdot = np.gradient(zf, dt, edge_order=2)
    xdot = np.gradient(xf, dt, edge_order=2)
    duration = n * dt  # whole periods: n = K T f_s
    tare = ff.sum() * dt / duration
    energy = np.abs((ff - tare) * zdot).sum() * dt
    distance = LEVER_M * xdot.sum() * dt
    return MASS_KG * GRAVITY * distance / energy


def time_per_call_us(fn, repeats=7):
    """CPU time per call (the minimum over repeats), comparable with Google Benchmark's CPU
    time on a machine shared with other work."""
    timer = timeit.Timer(fn, timer=time.process_time)
    number, _ = timer.autorange()
    return min(timer.repeat(repeat=repeats, number=number)) / number * 1e6


def run_cpp(bench):
    out = subprocess.run(
        [bench, "--benchmark_filter=BM_RewardOneFlap", "--benchmark_format=json",
         "--benchmark_repetitions=7", "--benchmark_min_time=0.2"],
        check=True, capture_output=True, text=True).stdout
    results = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "min":
            periods = int(b["run_name"].split("/")[1])
            results[periods] = (b["cpu_time"], b["reward"])
    return results


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bench", help="path of the bench_reward executable")
    args = parser.parse_args()
    print(f"numpy {np.__version__}, scipy {scipy.__version__}")
    cpp = run_cpp(args.bench) if args.bench else {}
    print(f"{'record':>10} {'numpy/scipy [us CPU]':>21} {'C++ [us CPU]':>13} {'ratio':>6}  reward")
    for periods in (1, 10):
        z, x, f = one_flap_record(periods)
        py_us = time_per_call_us(lambda: reward(z, x, f))
        r = reward(z, x, f)
        line = f"{periods:>8} s {py_us:>21.1f}"
        if periods in cpp:
            cpp_us, cpp_reward = cpp[periods]
            agree = abs(cpp_reward / r - 1.0)
            line += f" {cpp_us:>13.1f} {py_us / cpp_us:>6.1f}  {r:.6f} (C++ {cpp_reward:.6f})"
            if agree > 1e-5:
                raise SystemExit(f"rewards disagree by {agree:.2e}: {r} against {cpp_reward}")
        else:
            line += f"  {r:.6f}"
        print(line)


if __name__ == "__main__":
    main()
