#!/usr/bin/env python3
"""Curves of benchmarks/compare_strokes.sh: measured reward against trial, mean over seeds.

Usage: /usr/bin/python3 benchmarks/plot_compare_strokes.py LOG_DIR OUT_DIR
Each log is LOG_DIR/NAME@SEED.csv. Prints, per curve, the mean (sd across seeds) of the measured
reward over the last 100 trials and a Mann-Whitney U test of each against the spline (for the
parameterisations) or against --trace-decay 0 (for the traces); for the starts, the angle of each final spline w to the recorded optimum of
docs/figures/mock_plate_optimum.csv. The rewards are the measured ones of the perturbed
candidates (noisy), not the noise-free reward of w.
"""
import csv
import glob
import os
import sys

import matplotlib
import numpy as np
from scipy.stats import mannwhitneyu

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    reward = np.array([float(r["reward"]) if r["status"] == "ok" else np.nan for r in rows])
    n = sum(1 for k in rows[0] if k.startswith("w") and k[1:].isdigit())
    w = np.array([float(rows[-1][f"w{i}"]) for i in range(1, n + 1)])
    return reward, w


def main():
    log_dir, out = sys.argv[1], sys.argv[2]
    runs = {}
    for path in glob.glob(os.path.join(log_dir, "*@*.csv")):
        name, seed = os.path.basename(path)[:-4].split("@")
        runs.setdefault(name, {})[int(seed)] = load(path)
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "docs", "figures", "mock_plate_optimum.csv")) as f:
        opt = next(r for r in csv.DictReader(f) if r["name"] == "optimum")
    w_opt = np.array([float(opt[f"w{i}"]) for i in range(1, 6)])
    with open(os.path.join(out, "compare_strokes.csv"), "w", newline="") as f:
        out_csv = csv.writer(f)
        # Per run and trial, the mean and sd across seeds of the measured reward (NaN-free
        # trials only); the single-seed starts every 10th trial.
        out_csv.writerow(["run", "trial", "seeds", "mean_reward", "sd_reward"])
        for name in sorted(runs):
            curves = np.array([r for r, _ in runs[name].values()])
            step = 10 if name.startswith("start=") else 1
            for t in range(step - 1, curves.shape[1], step):
                column = curves[:, t][~np.isnan(curves[:, t])]
                sd = column.std(ddof=1) if len(column) > 1 else float("nan")
                mean = column.mean() if len(column) else float("nan")
                out_csv.writerow([name, t + 1, len(column), f"{mean:.6g}", f"{sd:.6g}"])
    late = {name: np.array([np.nanmean(r[-100:]) for r, _ in s.values()])
            for name, s in runs.items()}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    groups = [("policy=", axes[0], "parameterisation (--policy), from the sine"),
              ("trace=", axes[1], "eligibility trace (--trace-decay), spline")]
    for prefix, ax, title in groups:
        names = sorted(n for n in runs if n.startswith(prefix))
        baseline = "policy=spline" if prefix == "policy=" else "trace=0"
        for name in names:
            curves = np.array([r for r, _ in runs[name].values()])
            kernel = np.ones(20) / 20
            mean = np.convolve(np.nanmean(curves, axis=0), kernel, mode="valid")
            ax.plot(np.arange(20, curves.shape[1] + 1), mean, lw=1.5, label=name.split("=")[1])
            p = mannwhitneyu(late[name], late[baseline]).pvalue if name != baseline else np.nan
            print(f"{name:22s} late reward {late[name].mean():.3f} ± {late[name].std(ddof=1):.3f}"
                  f" (n = {len(late[name])}), Mann-Whitney p against {baseline} = {p:.3g}")
        ax.set(xlabel="trial", ylabel="measured reward (20-trial mean over 10 seeds)",
               title=title)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_strokes.png"), dpi=110)
    for name in sorted(n for n in runs if n.startswith("start=")):
        w = runs[name][1][1]
        w = w * np.sign(w @ w_opt)  # -w is the same stroke half a period later
        angle = np.degrees(np.arccos(np.clip(w @ w_opt / np.linalg.norm(w) /
                                             np.linalg.norm(w_opt), -1, 1)))
        print(f"{name:22s} final w / |w| = {np.round(w / np.linalg.norm(w), 3)}, "
              f"angle to the optimum {angle:.1f} deg, late reward {late[name][0]:.3f}")


if __name__ == "__main__":
    main()
