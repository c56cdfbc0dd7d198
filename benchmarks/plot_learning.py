#!/usr/bin/python3
"""Figures and statistics of the learning results (docs/learning.md) from the CSV written by
benchmarks/learning_curves:

    build/<dir>/benchmarks/learning_curves --figure all --out docs/figures
    /usr/bin/python3 benchmarks/plot_learning.py docs/figures

writes learning_fig5.png, learning_fig6.png and learning_fig7.png into that directory and prints
the shell-vs-Gaussian statistics of Fig. 5 (per-seed trials to 90 / 95 % of the optimum and final
true reward; Welch's t-test and the Mann-Whitney U test).

It also draws, from the CSV of benchmarks/stroke_waveforms and a default wpg-learn log
(scripts/make-figures.sh runs all three):
  stroke_knots.png     the 13 knots of SymmetricStroke and the --init presets (docs/guide.md);
  readme_learning.png  the learning curve of the log beside its stroke going from the square
                       to the triangle (README.md).
"""
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

OPTIMUM = 5.5843  # docs/figures/mock_plate_optimum.csv


def note(path):
    """The '#' line of a CSV written by learning_curves: the run's settings."""
    with open(path) as f:
        return next(line for line in f if line.startswith("#"))[1:].strip()


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def curves(rows, label_key, label):
    sel = [r for r in rows if r[label_key] == label]
    col = lambda k: np.array([float(r[k]) for r in sel])  # noqa: E731
    return {k: col(k) for k in ("trial", "measured_mean", "measured_sd", "true_mean", "true_sd")}


def plot_band(ax, c, colour, label, smooth=1):
    t, m, s = c["trial"], c["measured_mean"], c["measured_sd"]
    ok = np.isfinite(m)
    ax.fill_between(t[ok], (m - s)[ok], (m + s)[ok], color=colour, alpha=0.15, lw=0)
    ax.plot(t[ok], m[ok], color=colour, lw=0.8, alpha=0.7, label=f"{label}: measured, mean ± 1 sd")
    ok = np.isfinite(c["true_mean"])
    ax.errorbar(t[ok], c["true_mean"][ok], yerr=c["true_sd"][ok], color=colour, lw=1.6,
                capsize=1.5, elinewidth=0.7, label=f"{label}: true (noise-free) reward of w")


def seed_table(rows, label):
    sel = [r for r in rows if r["sampler" if "sampler" in r else "mode"] == label]
    get = lambda k: np.array([float(r[k]) for r in sel])  # noqa: E731
    return {k: get(k) for k in ("trials_to_90", "trials_to_95", "final_true_reward",
                                "late_true_reward", "final_angle_deg")}


def describe(name, x):
    reached = x[x >= 0]
    return (f"{name}: reached by {reached.size}/{x.size}; mean {reached.mean():.1f} ± "
            f"{reached.std(ddof=1):.1f} (sd), median {np.median(reached):.0f}")


def fig5_stats(out):
    rows = read_rows(out / "learning_fig5_seeds.csv")
    sh, ga = seed_table(rows, "shell"), seed_table(rows, "gaussian")
    n = len(sh["final_true_reward"])
    print(f"Fig. 5, {n} seeds per sampler (true reward = noise-free steady state of w; "
          f"optimum {OPTIMUM})")
    for key in ("trials_to_90", "trials_to_95"):
        print("  shell    " + describe(key, sh[key]))
        print("  gaussian " + describe(key, ga[key]))
        a, b = sh[key][sh[key] >= 0], ga[key][ga[key] >= 0]
        if a.size > 1 and b.size > 1:
            t = stats.ttest_ind(a, b, equal_var=False)
            u = stats.mannwhitneyu(a, b, alternative="two-sided")
            print(f"    Welch t = {t.statistic:.2f}, p = {t.pvalue:.3f}; "
                  f"Mann-Whitney U = {u.statistic:.1f}, p = {u.pvalue:.3f}")
    for key, unit in (("final_true_reward", ""), ("late_true_reward", ""),
                      ("final_angle_deg", " deg")):
        a, b = sh[key], ga[key]
        t = stats.ttest_ind(a, b, equal_var=False)
        u = stats.mannwhitneyu(a, b, alternative="two-sided")
        print(f"  {key}: shell {a.mean():.4f} ± {a.std(ddof=1):.4f}{unit}, gaussian "
              f"{b.mean():.4f} ± {b.std(ddof=1):.4f}{unit} (mean ± sd); Welch t = "
              f"{t.statistic:.2f}, p = {t.pvalue:.4f}; Mann-Whitney U = {u.statistic:.1f}, "
              f"p = {u.pvalue:.4f}")
        if key != "final_angle_deg":
            print(f"    as % of the optimum: shell {100 * a.mean() / OPTIMUM:.1f} %, gaussian "
                  f"{100 * b.mean() / OPTIMUM:.1f} %; >= 95 %: shell "
                  f"{int((a >= 0.95 * OPTIMUM).sum())}/{n}, gaussian "
                  f"{int((b >= 0.95 * OPTIMUM).sum())}/{n}")


def fig5(out):
    rows = read_rows(out / "learning_fig5.csv")
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for label, colour in (("shell", "tab:blue"), ("gaussian", "tab:red")):
        plot_band(ax, curves(rows, "sampler", label), colour, label)
    ax.axhline(OPTIMUM, color="k", ls="--", lw=0.8, label=f"optimum {OPTIMUM}")
    ax.axhline(0.95 * OPTIMUM, color="k", ls=":", lw=0.8, label="95 % of the optimum")
    n = rows[0]["runs"]
    ax.set(xlabel=f"trial ({note(out / 'learning_fig5.csv')})",
           ylabel="reward 1/c_mt",
           title=f"Fig. 5 analogue: shell vs Gaussian at matched RMS magnitude, {n} runs each")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_fig5.png", dpi=130)


def fig6(out):
    rows = read_rows(out / "learning_fig6.csv")
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    plot_band(ax, curves(rows, "mode", "online"), "tab:blue", "online shell")
    ax.axhline(OPTIMUM, color="k", ls="--", lw=0.8, label=f"optimum {OPTIMUM}")
    ax.axhline(0.95 * OPTIMUM, color="k", ls=":", lw=0.8, label="95 % of the optimum")
    n = rows[0]["runs"]
    ax.set(xlabel=f"trial ({note(out / 'learning_fig6.csv')})", ylabel="reward 1/c_mt",
           title=f"Fig. 6 analogue: online one-flap learning from the square, {n} runs")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_fig6.png", dpi=130)


def fig7(out):
    path = out / "learning_fig7.csv"
    rows = read_rows(path)
    col = lambda k: np.array([float(r[k]) for r in rows])  # noqa: E731
    t = col("t_s")
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for key, style, label in (("initial_m", "-", "initial (smoothed square)"),
                              ("intermediate_m", "-", "intermediate"),
                              ("final_m", "-", "final"),
                              ("triangle_m", ":", "triangle preset"),
                              ("optimum_m", "--", "recorded optimum")):
        ax.plot(t, 100 * col(key), style, lw=1.8 if style == "-" else 1.0, label=label)
    ax.set(xlabel="t [s]", ylabel="z [cm]", title="Fig. 7 analogue: waveforms during learning")
    ax.text(0.01, 0.02, note(path), transform=ax.transAxes, fontsize=6.5)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "learning_fig7.png", dpi=130)


def fig6_stats(out):
    rows = read_rows(out / "learning_fig6_seeds.csv")
    s = seed_table(rows, "online")
    n = len(s["final_true_reward"])
    print(f"Fig. 6, {n} online runs")
    for key in ("trials_to_90", "trials_to_95"):
        print("  " + describe(key, s[key]))
    r = s["final_true_reward"]
    print(f"  final true reward {r.mean():.4f} ± {r.std(ddof=1):.4f} "
          f"({100 * r.mean() / OPTIMUM:.1f} % of the optimum), min {r.min():.4f}; "
          f"angle to the optimum {s['final_angle_deg'].mean():.2f} ± "
          f"{s['final_angle_deg'].std(ddof=1):.2f} deg")


def read_columns(path):
    """A CSV with a header row as a dict of float columns."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


def stroke_knots(out):
    """Paper Fig. 3: the knots of SymmetricStroke and the spline through them; the presets."""
    z = read_columns(out / "stroke_waveforms.csv")
    knots = read_rows(out / "stroke_knots.csv")
    t = z["t_s"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)

    sel = [r for r in knots if r["stroke"] == "example"]
    kt = np.array([float(r["t_s"]) for r in sel])
    kz = 100 * np.array([float(r["z_m"]) for r in sel])
    w = [float(r["knot_value"]) for r in sel]
    ax.plot(t, 100 * z["example_m"], color="tab:blue", lw=1.8,
            label="periodic cubic spline through the knots")
    for tk in kt:
        ax.axvline(tk, color="0.85", lw=0.6, zorder=0)
    fixed = [0, 6, 12]
    free = [k for k in range(13) if k not in fixed]
    ax.plot(kt[free], kz[free], "o", color="tab:blue", ms=6, label="free knots: ±w1..w5")
    ax.plot(kt[fixed], kz[fixed], "s", mfc="white", mec="k", ms=6,
            label="fixed knots 1, 7, 13: z = 0")
    for k in free:  # each label off the curve: left of a knot on a flank going away from 0
        i = k if k < 6 else k - 6  # w_i, i = 1..5
        side = -1 if i < 3 else (1 if i > 3 else 0)
        up = 1 if k < 6 else -1
        ax.annotate(f"w{i}" if up > 0 else f"−w{i}", (kt[k], kz[k]), textcoords="offset points",
                    xytext=(9 * side, 8 * up), ha="center", va="center", fontsize=8.5)
    ax.set_xticks(kt, [str(k + 1) for k in range(13)], fontsize=8)
    ax.set_xlabel("knot k, at t = (k − 1) T/12")
    ax.set_ylabel("z [cm]")
    wtext = ", ".join(f"{v:g}" for v in w[1:6])
    ax.set_title(f"SymmetricStroke: 13 knots, 5 parameters (w = {wtext})", fontsize=10)
    ax.set_ylim(-3.7, 3.7)
    ax.legend(fontsize=7.5, loc="lower left")
    amplitude = 100 * np.abs(z["example_m"]).max()  # sampled finely enough for 3 digits
    ax.text(0.99, 0.98, f"scaled so that peak |z| = A = {amplitude:.3g} cm",
            transform=ax.transAxes, ha="right", va="top", fontsize=7.5)

    for name, colour in (("square", "tab:red"), ("sine", "tab:green"), ("triangle", "tab:purple")):
        sel = [r for r in knots if r["stroke"] == name]
        bx.plot(t, 100 * z[f"{name}_m"], color=colour, lw=1.6, label=f"--init {name}")
        bx.plot([float(r["t_s"]) for r in sel], [100 * float(r["z_m"]) for r in sel], "o",
                color=colour, ms=3.5)
    bx.set_xlabel(f"t [s]  (T = {t[-1]:g} s)")
    bx.set_title("The presets of wpg-learn --init, with their knots", fontsize=10)
    bx.legend(fontsize=8, loc="lower left")
    for a in (ax, bx):
        a.grid(alpha=0.3)
        a.axhline(0, color="k", lw=0.6)
    fig.tight_layout()
    fig.savefig(out / "stroke_knots.png", dpi=130)


def readme_learning(out):
    """The default wpg-learn run: its learning curve beside its stroke, square to triangle."""
    rows = read_rows(out / "readme_learning_log.csv")
    ok = [r for r in rows if r["status"] == "ok"]
    trial = np.array([int(r["trial"]) for r in ok])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [1.15, 1]})
    ax.plot(trial, [float(r["reward"]) for r in ok], ".", ms=3, color="0.6",
            label="measured reward of each trial (w + z)")
    ax.plot(trial, [float(r["baseline"]) for r in ok], color="k", lw=1.4,
            label="moving-average baseline")

    z = read_columns(out / "readme_learning_waveforms.csv")
    shown = [int(k[len("trial_"):-len("_m")]) for k in z if k.startswith("trial_")]
    colours = plt.cm.viridis_r(np.linspace(0.15, 1.0, len(shown)))
    for i, (n, colour) in enumerate(zip(shown, colours)):
        ax.axvline(n, color=colour, lw=1.2, ls="--",
                   label="trials whose stroke is drawn on the right" if i == 0 else None)
        label = "trial 0: --init square" if n == 0 else f"after trial {n}"
        bx.plot(z["t_s"], 100 * z[f"trial_{n}_m"], color=colour, lw=2, label=label)
    tri = read_columns(out / "stroke_waveforms.csv")
    bx.plot(tri["t_s"], 100 * tri["triangle_m"], "k:", lw=1.2, label="triangle preset")
    ax.set(xlabel="trial (one 1-s flap each)", ylabel="reward $1/c_{mt}$ (dimensionless)",
           title=f"Learning curve: wpg-learn with its defaults ({len(rows)} trials, seed 1)")
    ax.legend(fontsize=8, loc="lower right")
    bx.set(xlabel="t [s]", ylabel="z [cm]", title="The stroke: from the square to a triangle")
    bx.legend(fontsize=8, loc="lower left")
    for a in (ax, bx):
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "readme_learning.png", dpi=110)


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/figures")
    if (out / "learning_fig5.csv").exists():
        fig5(out)
        fig5_stats(out)
    if (out / "learning_fig6.csv").exists():
        fig6(out)
        fig6_stats(out)
    if (out / "learning_fig7.csv").exists():
        fig7(out)
    if (out / "stroke_knots.csv").exists():
        stroke_knots(out)
    if (out / "readme_learning_log.csv").exists():
        readme_learning(out)


if __name__ == "__main__":
    main()
