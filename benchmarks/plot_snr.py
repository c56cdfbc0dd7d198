#!/usr/bin/python3
"""Plot the SNR-vs-magnitude CSV of wpg-snr-curves (the analogue of paper Fig. 4).

    build/<dir>/benchmarks/wpg-snr-curves --csv docs/figures/snr_vs_magnitude.csv
    /usr/bin/python3 benchmarks/plot_snr.py docs/figures/snr_vs_magnitude.csv \
        docs/figures/snr_vs_magnitude.png

One panel per distribution: Monte-Carlo points with their 95 % intervals, the closed form of
docs/snr.md as lines, and the limits 3/(N-1) (eq. (12)) and 1/(N-1) (random walk).
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path, png_path):
    curves = defaultdict(list)  # (sampler, noise_var) -> rows
    dims = set()
    with open(csv_path, newline="") as f:
        for row in csv.DictReader(f):
            curves[(row["sampler"], float(row["noise_var"]))].append(row)
            dims.add(int(row["dim"]))
    if len(dims) != 1:
        sys.exit("plot_snr.py: expected one dimension in the CSV, got %s" % sorted(dims))
    n = dims.pop()
    samplers = [s for s in ("shell", "gaussian") if any(k[0] == s for k in curves)]
    noises = sorted({k[1] for k in curves})
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(1, len(samplers), figsize=(6 * len(samplers), 4.5), sharey=True,
                             squeeze=False)
    for ax, sampler in zip(axes[0], samplers):
        for i, noise in enumerate(noises):
            rows = curves.get((sampler, noise))
            if not rows:
                continue
            color = cmap(i / max(1, len(noises) - 1))
            m = [float(r["magnitude"]) for r in rows]
            mc = [float(r["snr_mc"]) for r in rows]
            lo = [float(r["snr_mc"]) - float(r["snr_mc_low"]) for r in rows]
            hi = [float(r["snr_mc_high"]) - float(r["snr_mc"]) for r in rows]
            ax.errorbar(m, mc, yerr=[lo, hi], fmt="o", ms=2.5, color=color, elinewidth=0.8,
                        label=r"$\sigma_v^2$ = %g" % noise)
            exact = [(float(r["magnitude"]), float(r["snr_analytic"])) for r in rows
                     if r["snr_analytic"]]
            if exact:
                ax.plot(*zip(*exact), "-", color=color, lw=1.2)
        ax.axhline(3.0 / (n - 1), color="grey", ls="--", lw=0.8)
        ax.axhline(1.0 / (n - 1), color="grey", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel(r"sampling magnitude $\sqrt{E|z|^2}$ (%s)"
                      % ("radius r" if sampler == "shell" else r"$\sigma\sqrt{N}$"))
        ax.set_title("%s sampling, N = %d" % (sampler, n))
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("SNR, paper eq. (5)")
    axes[0][-1].legend(fontsize=8, loc="upper right")
    fig.suptitle("SNR vs sampling magnitude: points Monte-Carlo (95 % CI; with common random "
                 "numbers their errors are correlated), lines closed form; dashed 3/(N-1), "
                 "dotted 1/(N-1)", fontsize=9)
    fig.tight_layout()
    fig.savefig(png_path, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_snr.py IN.csv OUT.png")
    main(sys.argv[1], sys.argv[2])
