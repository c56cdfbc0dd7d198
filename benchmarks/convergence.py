#!/usr/bin/python3
"""Convergence of wpg-learn on MockPlate, measured honestly (docs/learning.md, "Honest convergence").

Runs `wpg-learn --truth` for each seed of each configuration and reports, per configuration:
- true95: trials until the true reward of w reaches 95 % of the optimum (NaN if never), per seed;
- ma95: trials until the 20-trial moving average of the logged learning-trial reward does;
- the counts within 200 and 400 trials, the mean of each, and the final true reward.

  benchmarks/convergence.py --learn build/release/examples/wpg-learn --seeds 10 \\
      --config auto02="--radius auto --radius-init 0.02" --config fixed10="--radius 0.1"
"""
import argparse
import csv
import math
import os
import shlex
import subprocess
import sys
import tempfile

OPTIMUM = 5.5843  # docs/figures/mock_plate_optimum.csv, the noise-free optimum


def optimum(root):
    with open(os.path.join(root, "docs/figures/mock_plate_optimum.csv")) as f:
        for row in csv.DictReader(f):
            if row["name"] == "optimum":
                return float(row["reward"])
    return OPTIMUM


def run(learn, args, seed, trials, tmp, reward_scale=1.0):
    log = os.path.join(tmp, f"s{seed}.csv")
    cmd = [learn, "--quiet", "--overwrite", "--truth", "--seed", str(seed), "--trials",
           str(trials), "--log", log] + shlex.split(args)
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL)
    learning, truth, radius = [], [], []
    with open(log) as f:
        for row in csv.DictReader(f):
            if row["status"] == "evaluation":
                continue
            truth.append(float(row["true_reward"]))
            if row["status"] == "ok":
                learning.append(float(row["reward"]))
            z = [float(row[f"z{i}"]) for i in range(1, 6)]
            w = [float(row[f"w{i}"]) for i in range(1, 6)]
            radius.append(math.sqrt(sum(v * v for v in z)) / math.sqrt(sum(v * v for v in w)))
    return learning, truth, radius


def first_at(values, level):
    for i, v in enumerate(values):
        if v >= level:
            return i + 1
    return math.nan


def moving(values, n=20):
    return [sum(values[i - n + 1:i + 1]) / n for i in range(n - 1, len(values))]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--learn", required=True)
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--trials", type=int, default=400)
    p.add_argument("--config", action="append", required=True, help="NAME=ARGS")
    p.add_argument("--csv", help="write one row per configuration and seed here")
    a = p.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    level = 0.95 * optimum(root)
    out = []
    print(f"{'config':14s} {'true<=200':>9s} {'ma<=400':>8s} {'mean true95':>11s} "
          f"{'mean ma95':>9s} {'final true %':>12s} {'final radius %':>14s}")
    with tempfile.TemporaryDirectory() as tmp:
        for spec in a.config:
            name, args = spec.split("=", 1)
            t95, m95, final, rad = [], [], [], []
            for seed in range(1, a.seeds + 1):
                learning, truth, radius = run(a.learn, args, seed, a.trials, tmp)
                t = first_at(truth, level)
                m = first_at(moving(learning), level)
                m = m + 19 if not math.isnan(m) else m
                t95.append(t)
                m95.append(m)
                final.append(truth[-1] / optimum(root) * 100)
                rad.append(sum(radius[-20:]) / 20 * 100)
                out.append([name, seed, t, m, truth[-1], rad[-1]])
            within = lambda xs, n: sum(1 for x in xs if x <= n)
            mean = lambda xs: sum(x if not math.isnan(x) else a.trials + 1 for x in xs) / len(xs)
            print(f"{name:14s} {within(t95, 200):>6d}/{a.seeds:<2d} {within(m95, 400):>5d}/{a.seeds:<2d}"
                  f" {mean(t95):>11.1f} {mean(m95):>9.1f} {sorted(final)[len(final)//2]:>12.1f}"
                  f" {sorted(rad)[len(rad)//2]:>14.2f}", flush=True)
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["config", "seed", "true95", "ma95", "final_true", "final_radius_pct"])
            w.writerows(out)


if __name__ == "__main__":
    sys.exit(main())
