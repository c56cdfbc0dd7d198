#!/usr/bin/env python3
"""Collects the wpg-learn logs of benchmarks/learn_timing.sh and draws the T and A trajectories.

Usage: /usr/bin/python3 benchmarks/plot_learn_timing.py LOG_DIR OUT_DIR
The played T and A of every trial are the log's period_s and amplitude_m columns; the learned T
and A after each trial are w's last two coordinates mapped back through the bounds (u = |w0|
(x - min) / (max - min), wpg::TimedStroke).
"""
import csv
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

T_BOUNDS, A_BOUNDS = (0.8, 1.6), (0.02, 0.04)


def main():
    log_dir, out = sys.argv[1], sys.argv[2]
    runs = {}
    for path in sorted(glob.glob(os.path.join(log_dir, "seed*.csv")),
                       key=lambda p: int(os.path.basename(p)[4:-4])):
        seed = int(os.path.basename(path)[4:-4])
        with open(path) as f:
            rows = list(csv.DictReader(f))
        n = sum(1 for k in rows[0] if k.startswith("w") and k[1:].isdigit())
        w0 = [1.0] * (n - 2)  # --init square: |w0| = sqrt(5), the scale of the timing coordinates
        scale = math.sqrt(sum(x * x for x in w0))
        learned = []
        for r in rows:
            uT, uA = float(r[f"w{n - 1}"]), float(r[f"w{n}"])
            learned.append((T_BOUNDS[0] + uT / scale * (T_BOUNDS[1] - T_BOUNDS[0]),
                            A_BOUNDS[0] + uA / scale * (A_BOUNDS[1] - A_BOUNDS[0])))
        runs[seed] = (rows, learned)
    with open(os.path.join(out, "learn_timing.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "trial", "status", "reward", "played_period_s", "played_amplitude_m",
                    "learned_period_s", "learned_amplitude_m"])
        for seed, (rows, learned) in runs.items():
            for r, (T, A) in zip(rows, learned):
                w.writerow([seed, r["trial"], r["status"], r["reward"], r["period_s"],
                            r["amplitude_m"], repr(T), repr(A)])
    ok = 0
    with open(os.path.join(out, "learn_timing_final.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seed", "period_s", "amplitude_m", "period_within_5pct_of_max",
                    "amplitude_within_5pct_of_min"])
        for seed, (rows, learned) in runs.items():
            T, A = learned[-1]
            t_ok, a_ok = T >= 0.95 * T_BOUNDS[1], A <= 1.05 * A_BOUNDS[0]
            ok += t_ok and a_ok
            w.writerow([seed, repr(T), repr(A), int(t_ok), int(a_ok)])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for seed, (rows, learned) in runs.items():
        trials = [int(r["trial"]) for r in rows]
        ax1.plot(trials, [T for T, _ in learned], lw=1)
        ax2.plot(trials, [1000 * A for _, A in learned], lw=1)
    ax1.axhline(0.95 * T_BOUNDS[1], color="k", ls=":", lw=1, label="95 % of the upper bound")
    ax2.axhline(1000 * 1.05 * A_BOUNDS[0], color="k", ls=":", lw=1, label="105 % of the lower bound")
    ax1.set(xlabel="trial", ylabel="learned period T [s]", ylim=T_BOUNDS)
    ax2.set(xlabel="trial", ylabel="learned amplitude A [mm]", ylim=[1000 * a for a in A_BOUNDS])
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(loc="best")
    fig.suptitle(f"MockPlate, learning T and A with the shape, {len(runs)} seeds: "
                 f"{ok}/{len(runs)} end within 5 % of both bounds")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "learn_timing.png"), dpi=110)
    print(f"{ok}/{len(runs)} seeds end with T >= 0.95 max and A <= 1.05 min")


if __name__ == "__main__":
    main()
