#!/usr/bin/python3
"""The figures of docs/learning.md, "The SNR-tuned radius": from wpg-learn logs written with
--truth --eval-every K, the radius |z| / |w| against trials, and the measured, evaluated and true
reward against trials, for the fixed 10 % radius and --radius auto.

  plot_convergence.py OUT_DIR NAME=LOG [NAME=LOG ...]
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker

OPTIMUM = 5.5843  # docs/figures/mock_plate_optimum.csv


def read(log):
    rows = {"trial": [], "radius": [], "reward": [], "true": [], "eval_trial": [], "eval": []}
    with open(log) as f:
        for row in csv.DictReader(f):
            trial = int(row["trial"])
            if row["status"] == "evaluation":
                rows["eval_trial"].append(trial)
                rows["eval"].append(float(row["reward"]))
                continue
            w = math.sqrt(sum(float(row[f"w{i}"]) ** 2 for i in range(1, 6)))
            z = math.sqrt(sum(float(row[f"z{i}"]) ** 2 for i in range(1, 6)))
            rows["trial"].append(trial)
            rows["radius"].append(100 * z / w)
            rows["reward"].append(float(row["reward"]) if row["status"] == "ok" else math.nan)
            rows["true"].append(float(row["true_reward"]))
    return rows


def moving(values, n=20):
    return [math.nan] * (n - 1) + [sum(values[i - n + 1:i + 1]) / n
                                   for i in range(n - 1, len(values))]


def main():
    out = sys.argv[1]
    runs = [(spec.split("=", 1)[0], read(spec.split("=", 1)[1])) for spec in sys.argv[2:]]
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, r in runs:
        ax.plot(r["trial"], r["radius"], lw=1, label=name)
    ax.set_xlabel("trial")
    ax.set_ylabel("shell radius |z| / |w| [%]")
    ax.set_yscale("log")
    ax.set_yticks([1, 2, 5, 10, 20, 50])
    ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_title("Shell radius against trials (MockPlate, default noise, seed 1; auto is dithered ±25 %)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "radius_vs_trials.png"), dpi=110)

    fig, axes = plt.subplots(1, len(runs), figsize=(6 * len(runs), 4.5), sharey=True)
    for ax, (name, r) in zip(axes if len(runs) > 1 else [axes], runs):
        ax.plot(r["trial"], r["reward"], ".", ms=2, color="#8888cc", label="measured (w + z)")
        ax.plot(r["trial"], moving(r["reward"]), color="#3333aa", lw=1.5,
                label="measured, 20-trial mean")
        ax.plot(r["eval_trial"], r["eval"], "s-", ms=3, lw=0.8, color="#228822",
                label="evaluated (w, --eval-every)")
        ax.plot(r["trial"], r["true"], color="black", lw=2, label="true reward of w (--truth)")
        ax.axhline(OPTIMUM, ls="--", color="#555555", label=f"optimum {OPTIMUM}")
        ax.axhline(0.95 * OPTIMUM, ls=":", color="#555555", label="95 % of the optimum")
        ax.set_title(name)
        ax.set_xlabel("trial")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("reward 1/c_mt")
    axes[0].set_ylim(0, 8)
    axes[0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "measured_evaluated_true.png"), dpi=110)


if __name__ == "__main__":
    main()
