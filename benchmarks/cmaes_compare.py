#!/usr/bin/python3
"""wpg-learn --radius auto against CMA-ES (Debian's python3-cmaes) on MockPlate, paired seeds.

Both learn the stroke from the square with one-flap online trials on the same simulated plate
(seed S for both: wpg-learn --seed S, and the plate of benchmarks/mock_plate_serve --seed S, one
trial after another), with the same initial step: wpg's shell radius 10 % of |w|, CMA-ES's sigma
10 % of |w| / sqrt(5) (the same RMS step), at CMA-ES's default population (8 for 5 parameters).
The recommended policy is wpg's w and CMA-ES's mean; its true reward is the noise-free
steady-state reward. Per seed: trials until the true reward of the recommended policy reaches
95 % of the optimum, the final true reward, the mean measured reward of the last 50 trials.

  benchmarks/cmaes_compare.py --bin build/release --seeds 50 --csv out.csv
"""
import argparse
import csv
import math
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np
from cmaes import CMA

SQUARE = [1.0, 1.0, 1.0, 1.0, 1.0]


def optimum(root):
    with open(os.path.join(root, "docs/figures/mock_plate_optimum.csv")) as f:
        for row in csv.DictReader(f):
            if row["name"] == "optimum":
                return float(row["reward"])
    raise SystemExit("no optimum row in docs/figures/mock_plate_optimum.csv")


def first_at(values, level):
    return next((i + 1 for i, v in enumerate(values) if v >= level), math.inf)


def wpg_run(learn, seed, trials, tmp):
    log = os.path.join(tmp, f"wpg{seed}.csv")
    subprocess.run([learn, "--quiet", "--overwrite", "--truth", "--radius", "auto", "--seed",
                    str(seed), "--trials", str(trials), "--log", log], check=True,
                   stderr=subprocess.DEVNULL)
    truth, measured = [], []
    with open(log) as f:
        for row in csv.DictReader(f):
            truth.append(float(row["true_reward"]))
            measured.append(float(row["reward"]) if row["status"] == "ok" else math.nan)
    return truth, measured


def cmaes_run(serve, seed, trials):
    plate = subprocess.Popen([serve, "--seed", str(seed)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True, bufsize=1)

    def ask(line):
        plate.stdin.write(line + "\n")
        plate.stdin.flush()
        return [float(v) for v in plate.stdout.readline().split()]

    x0 = np.array(SQUARE)
    opt = CMA(mean=x0, sigma=0.1 * np.linalg.norm(x0) / math.sqrt(5), seed=seed)
    truth, measured = [], []
    mean_truth = ask("t " + " ".join(map(repr, x0)))[0]
    while len(truth) < trials:
        told = []
        for _ in range(opt.population_size):
            x = opt.ask()
            reward, _ = ask(" ".join(map(repr, x)))
            measured.append(reward)
            # A stroke outside the envelope is not played: scored as doing nothing (reward 0).
            told.append((x, -(reward if math.isfinite(reward) else 0.0)))
            truth.append(mean_truth)  # the recommended policy during this trial
            if len(truth) == trials:
                break
        if len(told) == opt.population_size:
            opt.tell(told)
            # python3-cmaes 0.9.1 keeps the mean in _mean (no public accessor)
            mean_truth = ask("t " + " ".join(map(repr, opt._mean)))[0]
            truth[-1] = mean_truth  # after the generation's last trial: the new mean
    plate.stdin.close()
    plate.wait()
    return truth, measured


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default="build/release", help="the release build directory")
    p.add_argument("--seeds", type=int, default=50)
    p.add_argument("--trials", type=int, default=400)
    p.add_argument("--csv", help="one row per seed")
    a = p.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    best = optimum(root)
    level = 0.95 * best
    learn = os.path.join(a.bin, "examples/wpg-learn")
    serve = os.path.join(a.bin, "benchmarks/mock_plate_serve")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, a.seeds + 1):
            row = [seed]
            for truth, measured in (wpg_run(learn, seed, a.trials, tmp),
                                    cmaes_run(serve, seed, a.trials)):
                last = [m for m in measured[-50:] if math.isfinite(m)]
                row += [first_at(truth, level), truth[-1] / best * 100,
                        statistics.mean(last), min(truth[first_at(truth, level):] or [math.nan])
                        / best * 100 if first_at(truth, level) < math.inf else math.nan]
            rows.append(row)
            print(" ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in row),
                  file=sys.stderr, flush=True)
    names = ["trials_to_95", "final_true_pct", "last50_measured", "min_true_after_95_pct"]
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["seed"] + [f"wpg_{n}" for n in names] + [f"cmaes_{n}" for n in names])
            w.writerows(rows)
    med = lambda i: statistics.median(r[i] for r in rows)
    n = len(rows)
    sooner = sum(1 for r in rows if r[1] < r[5])
    ties = sum(1 for r in rows if r[1] == r[5])
    stays = lambda i: sum(1 for r in rows if r[i] >= 95.0)
    print(f"| | wpg --radius auto | CMA-ES (python3-cmaes, population 8) |")
    print(f"|---|---|---|")
    print(f"| median trials to 95 % (true reward of w / of the mean) | {med(1):g} | {med(5):g} |")
    print(f"| seeds where it gets there sooner (of {n}; {ties} ties) | {sooner} | "
          f"{n - sooner - ties} |")
    print(f"| never reaches 95 % in {a.trials} trials | {sum(1 for r in rows if r[1] == math.inf)} | "
          f"{sum(1 for r in rows if r[5] == math.inf)} |")
    print(f"| median final true reward, % of optimum | {med(2):.1f} | {med(6):.1f} |")
    print(f"| median measured reward, last 50 trials | {med(3):.3f} | {med(7):.3f} |")
    print(f"| seeds staying >= 95 % once there | {stays(4)} | {stays(8)} |")


if __name__ == "__main__":
    sys.exit(main())
