#!/usr/bin/python3
"""Plots the MockPlate analogues of paper Figs. 2 and 8 from the CSV that
mock_plate_figures writes.

    /usr/bin/python3 benchmarks/plot_mock_plate.py docs/figures
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ONSET_FIT_MIN_HZ = 0.4  # fit the linear law above the onset, as tests/test_mock_plate.cpp does


def main(folder):
    spin = np.genfromtxt(f"{folder}/mock_plate_spin_down.csv", delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(spin["time_s"], spin["water_rad_s"], label="water")
    ax.plot(spin["time_s"], spin["air_rad_s"], label="air")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angular speed [rad/s]")
    ax.set_title("MockPlate spin-down (cf. paper Fig. 2)")
    ax.set_ylim(bottom=0)
    ax.legend()
    fig.tight_layout()
    fig.savefig(f"{folder}/mock_plate_spin_down.png", dpi=120)

    sweep = np.genfromtxt(f"{folder}/mock_plate_speed_frequency.csv", delimiter=",", names=True)
    f = sweep["frequency_hz"]
    u = sweep["forward_speed_m_s"]
    above = f >= ONSET_FIT_MIN_HZ
    slope, intercept = np.polyfit(f[above], u[above], 1)
    fit = slope * f[above] + intercept
    r2 = 1 - np.sum((u[above] - fit) ** 2) / np.sum((u[above] - u[above].mean()) ** 2)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.errorbar(f, u, yerr=sweep["forward_speed_sd_m_s"], fmt="o", ms=4, label="MockPlate, sine")
    ff = np.linspace(-intercept / slope, f.max(), 50)
    ax.plot(ff, slope * ff + intercept, "-",
            label=f"fit above {ONSET_FIT_MIN_HZ} Hz: {slope:.3f} (f - {-intercept / slope:.3f} Hz)"
                  f", $R^2$ = {r2:.4f}")
    ax.set_xlabel("flapping frequency f [Hz]")
    ax.set_ylabel("forward (tip) speed [m/s]")
    ax.set_title("MockPlate forward speed (cf. paper Fig. 8)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{folder}/mock_plate_speed_frequency.png", dpi=120)
    print(f"Fig. 8 fit above {ONSET_FIT_MIN_HZ} Hz: slope {slope:.4f} m, intercept {intercept:.4f} m/s, "
          f"onset {-intercept / slope:.4f} Hz, R^2 {r2:.5f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/figures")
