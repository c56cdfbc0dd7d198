#!/usr/bin/python3
"""The learner's per-trial math in numpy/scipy, timed against BM_LearnerTrialOverhead/0 of
benchmarks/bench_learner.cpp (the learner with no log and no checkpoint, on a replayed record).

One trial, as wpg::Learner does it without files:
  ask   shell draw z = r u (u uniform on the 5-sphere), candidate w + z;
  waveform  the periodic cubic spline through the 13 knots of SymmetricStroke (0, w, 0, -w, 0 at
            t = kT/12), scaled so that its exact peak |z| (at the roots of z') is the amplitude;
  safety    exact peak |z'| (at the roots of z'') and |z''| (at the knots) against the envelope;
  sampling  1000 setpoints z(i / f_s);
  reward    benchmarks/reward_reference.py's reward() on a 1000-sample one-flap record;
  tell      dw = eta (J - b) z, w renormalised to |w0|, moving-average baseline.

Usage (Debian's python3-numpy and python3-scipy):
  /usr/bin/python3 benchmarks/learner_reference.py [--bench build/<dir>/benchmarks/bench_learner]

With --bench it also runs the C++ benchmark in the same session and prints the ratio
numpy / C++. Both sides report CPU time per trial, the minimum over 7 repetitions.
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import scipy
from scipy.interpolate import CubicSpline

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reward_reference import one_flap_record, reward, time_per_call_us  # noqa: E402

FS = 1000.0
PERIOD_S = 1.0
AMPLITUDE_M = 0.03
MAX_VELOCITY = 0.8
MAX_ACCELERATION = 30.0
RADIUS_FRACTION, ETA, GAMMA = 0.10, 0.15, 0.2  # StrokeLearningParams


class Learner:
    def __init__(self, record):
        self.rng = np.random.default_rng(1)
        self.w = np.ones(5)
        self.norm = np.linalg.norm(self.w)
        self.radius = RADIUS_FRACTION * self.norm
        self.baseline = None
        self.record = record
        self.knot_t = np.arange(13) * PERIOD_S / 12.0
        self.sample_t = np.arange(int(PERIOD_S * FS)) / FS

    def waveform(self, w):
        y = np.concatenate(([0.0], w, [0.0], -w, [0.0]))
        s = CubicSpline(self.knot_t, y, bc_type="periodic")
        ds, dds = s.derivative(), s.derivative(2)
        peak = np.abs(s(np.concatenate((ds.roots(extrapolate=False), self.knot_t)))).max()
        scale = AMPLITUDE_M / peak
        v = np.abs(ds(np.concatenate((dds.roots(extrapolate=False), self.knot_t)))).max() * scale
        a = np.abs(dds(self.knot_t)).max() * scale
        return s, scale, v, a

    def trial(self):
        u = self.rng.standard_normal(5)
        z = self.radius * u / np.linalg.norm(u)
        s, scale, v, a = self.waveform(self.w + z)
        if v > MAX_VELOCITY or a > MAX_ACCELERATION:
            return None
        setpoints = scale * s(self.sample_t)
        j = reward(*self.record)
        b = j if self.baseline is None else self.baseline
        self.w = self.w + ETA * (j - b) * z
        self.w *= self.norm / np.linalg.norm(self.w)
        self.baseline = j if self.baseline is None else (1 - GAMMA) * self.baseline + GAMMA * j
        return setpoints[0] + j


def run_cpp(bench):
    out = subprocess.run(
        [bench, "--benchmark_filter=BM_LearnerTrialOverhead/0$", "--benchmark_format=json",
         "--benchmark_repetitions=7", "--benchmark_min_time=0.2"],
        check=True, capture_output=True, text=True).stdout
    times = [b["cpu_time"] for b in json.loads(out)["benchmarks"] if b["run_type"] == "iteration"]
    if not times:
        raise SystemExit("bench_learner printed no BM_LearnerTrialOverhead/0 repetitions")
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bench", help="path of the bench_learner executable")
    args = parser.parse_args()
    print(f"numpy {np.__version__}, scipy {scipy.__version__}")
    learner = Learner(one_flap_record(1))
    py_us = time_per_call_us(learner.trial)
    reward_us = time_per_call_us(lambda: reward(*learner.record))
    print(f"numpy/scipy trial without files: {py_us:.1f} us CPU "
          f"(of which the reward {reward_us:.1f} us)")
    if args.bench:
        cpp_us = run_cpp(args.bench)
        print(f"C++ Learner trial without files: {cpp_us:.1f} us CPU; ratio numpy / C++ "
              f"{py_us / cpp_us:.1f}")


if __name__ == "__main__":
    main()
