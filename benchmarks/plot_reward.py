#!/usr/bin/python3
"""Plots docs/figures/reward_signals.png from the CSV that reward_signals writes.

    build/release/benchmarks/reward_signals --out docs/figures
    /usr/bin/python3 benchmarks/plot_reward.py docs/figures
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(folder):
    s = np.genfromtxt(f"{folder}/reward_signals.csv", delimiter=",", names=True)
    r = np.genfromtxt(f"{folder}/reward_filter_response.csv", delimiter=",", names=True)
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 8))

    ax = axes[0]
    raw = 1e3 * (s["zdot_raw_m_s"] - s["zdot_true_m_s"])
    filtered = 1e3 * (s["zdot_filtered_m_s"] - s["zdot_true_m_s"])
    ax.plot(s["time_s"], raw, lw=0.6, color="0.6",
            label=f"raw 3-point derivative (rms {np.sqrt(np.mean(raw ** 2)):.2f} mm/s)")
    ax.plot(s["time_s"], filtered, lw=1.2,
            label=f"derivative of low-passed z (rms {np.sqrt(np.mean(filtered ** 2)):.3f} mm/s)")
    ax.set_ylabel("ż error [mm/s]")
    ax.set_title("Heave-speed error, 10 µm encoder at 1 kHz (peak ż = 314 mm/s)")
    ax.legend(fontsize=7, loc="upper right")

    ax = axes[1]
    ax.plot(s["time_s"], s["force_measured_n"], lw=0.6, color="0.6", label="measured F_z (5 N static load, 0.05 N noise)")
    ax.plot(s["time_s"], s["force_filtered_tared_n"], lw=1.2, label="low-passed, tared")
    ax.plot(s["time_s"], s["force_true_dynamic_n"], "k--", lw=0.8, label="exact dynamic c ż")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("F_z [N]")
    ax.set_title("Load-cell force")
    ax.legend(fontsize=7, loc="center right")

    ax = axes[2]
    ax.semilogy(r["frequency_hz"], r["formula_gain"], "k-", lw=1, label="|H|² = 1/(1+(tan(πf/fs)/tan(πfc/fs))^8)")
    ax.semilogy(r["frequency_hz"], r["measured_gain"], "o", ms=3, label="measured (filtered sines)")
    ax.axvline(20.0, color="0.7", lw=0.8)
    ax.set_ylim(1e-6, 2)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude gain")
    ax.set_title("Forward-backward Butterworth, order 4, fc = 20 Hz, fs = 1 kHz")
    ax.legend(fontsize=7, loc="lower left")

    fig.tight_layout()
    fig.savefig(f"{folder}/reward_signals.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/figures")
