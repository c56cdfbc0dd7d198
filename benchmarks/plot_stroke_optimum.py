#!/usr/bin/env python3
"""Bar chart of docs/figures/stroke_optimum.csv (benchmarks/stroke_optimum): the best noise-free
reward of each stroke parameterisation on MockPlate, as a percentage of the spline's.

Usage: /usr/bin/python3 benchmarks/plot_stroke_optimum.py CSV PNG
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    with open(sys.argv[1]) as f:
        rows = list(csv.DictReader(f))
    names = [r["policy"] for r in rows]
    percent = [float(r["percent_of_spline"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    bars = ax.bar(names, percent, color=["tab:red", "tab:blue", "tab:orange", "tab:green"])
    for bar, r in zip(bars, rows):
        ax.text(bar.get_x() + bar.get_width() / 2, bar.get_height() + 0.1,
                f"{float(r['reward']):.3f}", ha="center", fontsize=9)
    ax.set(ylabel="best reward, % of the spline's", ylim=(95, 102.5),
           title="Best stroke of each parameterisation, noise-free MockPlate (A 3 cm, T 1 s)")
    ax.title.set_fontsize(9)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
