#!/usr/bin/python3
"""Independent numpy implementation of the noise-free MockPlate (docs/mock-plate.md,
"Equations"), run in the same session as the C++ benchmark: it checks that both give the same
steady trial and reports the C++ speed-up as a ratio.

    /usr/bin/python3 benchmarks/mock_plate_reference.py build/release/benchmarks/bench_mock_plate

The case is BM_MockPlate_OneFlap_NoiseFreeSine: z_c = 3 cm sin(2 pi t / 1 s) sampled at 1 kHz,
from rest, 15 settling periods, then one recorded period.
"""
import json
import math
import subprocess
import sys
import time

import numpy as np

# Default MockPlateParams, water (docs/mock-plate.md, "Constants").
RHO, NU = 998.2, 1.004e-6
L, C, T_PLATE, RHO_TI, HUB = 0.72, 0.05, 0.003175, 4506.0, 1.0e-4
C_DZ, C_A, C_T, C_E = 5.0, 1.0, 1.2, 1.0
TAU_C, B_V, EPS = 4.0e-3, 1.5e-3, 0.02
F_N, ZETA = 10.0, 0.7
FS = 1000.0

MASS = RHO_TI * L * C * T_PLATE
HEAVE_MASS = MASS + C_A * RHO * math.pi * C * C / 4 * L
INERTIA = MASS * (L * L + C * C) / 12 + HUB
HALF = L / 2
K_DRAG = 0.5 * RHO * C_DZ * C * L
R_G2 = L * L / 12
K_THRUST = 0.5 * RHO * C_T * C * HALF**2
K_FORM = 0.25 * RHO * C_E * T_PLATE * HALF**4
K_SKIN = 4 * 0.664 * RHO * math.sqrt(NU * C) * HALF**3.5 / 3.5
WN = 2 * math.pi * F_N
KP, KD = WN * WN, 2 * ZETA * WN


def rates(c, cdot, z, v, w):
    a = KP * (c - z) + KD * (cdot - v)
    force = HEAVE_MASS * a + K_DRAG * math.sqrt(v * v + R_G2 * w * w) * v
    torque = (K_THRUST * v * v - K_FORM * w * abs(w) - K_SKIN * w * math.sqrt(abs(w))
              - TAU_C * min(1.0, max(-1.0, w / EPS)) - B_V * w)
    return np.array([v, a, w, torque / INERTIA, abs(force * v)])


def simulate(setpoints, settling, periods):
    """Returns (energy, distance) of the recorded periods."""
    n = len(setpoints)
    h = 1.0 / FS
    y = np.zeros(5)  # z, v, x, omega, energy
    x_start = energy_start = 0.0
    for i in range(n * (settling + periods)):
        if i == n * settling:
            x_start, energy_start = y[2], y[4]
        c0, c1 = setpoints[i % n], setpoints[(i + 1) % n]
        cdot = (c1 - c0) * FS
        k1 = rates(c0, cdot, *y[:2], y[3])
        y1 = y + 0.5 * h * k1
        k2 = rates(c0 + 0.5 * h * cdot, cdot, *y1[:2], y1[3])
        y2 = y + 0.5 * h * k2
        k3 = rates(c0 + 0.5 * h * cdot, cdot, *y2[:2], y2[3])
        y3 = y + h * k3
        k4 = rates(c0 + h * cdot, cdot, *y3[:2], y3[3])
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y[4] - energy_start, y[2] - x_start


def main(bench):
    out = subprocess.run([bench, "--benchmark_format=json", "--benchmark_filter=NoiseFreeSine"],
                         check=True, capture_output=True, text=True).stdout
    cpp = json.loads(out)["benchmarks"][0]
    setpoints = 0.03 * np.sin(2 * math.pi * np.arange(1000) / FS)
    start = time.process_time()
    energy, distance = simulate(setpoints, 15, 1)
    elapsed = time.process_time() - start
    numpy_rtf = 16.0 / elapsed
    print(f"steady trial   C++: E = {cpp['settled_energy_j']:.9f} J, dx = {cpp['settled_distance_rad']:.9f} rad")
    print(f"             numpy: E = {energy:.9f} J, dx = {distance:.9f} rad")
    rel = max(abs(energy / cpp["settled_energy_j"] - 1), abs(distance / cpp["settled_distance_rad"] - 1))
    print(f"largest relative difference {rel:.2e}")
    print(f"real-time factor  C++ {cpp['real_time_factor']:.0f}x, numpy {numpy_rtf:.1f}x, "
          f"ratio {cpp['real_time_factor'] / numpy_rtf:.0f}")
    print(f"allocations per flap (C++): {cpp['allocations_per_flap']:.0f}")
    return 0 if rel < 1e-6 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build/release/benchmarks/bench_mock_plate"))
