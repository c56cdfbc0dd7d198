#!/usr/bin/env python3
"""Reference values for tests/test_strokes.cpp: FourierStroke and BaseWaveformStroke.

Run with Debian's interpreter: /usr/bin/python3 tests/reference/stroke_reference.py
Independent of the C++: the waveforms' derivatives come from sympy's symbolic differentiation of
their definitions, the peaks from a dense grid (2^16 points per period) refined by scipy's
bounded scalar minimiser around each local maximum. It prints C++ arrays: rows of
(t, z(t), z'(t), z''(t)) and the peaks (|z|, |z'|, |z''|) of each case, already scaled to the
stroke's amplitude.
"""
import numpy as np
import sympy as sp
from scipy.optimize import minimize_scalar

t = sp.symbols("t", real=True)
AMPLITUDE, PERIOD = 0.04, 1.25
OMEGA = 2 * sp.pi / PERIOD
BETA, S = sp.Rational(5, 2), sp.Rational(49, 50)  # BaseWaveform's kSquareSharpness, kTriangleSharpness


def fourier(w):
    return sum(c * sp.sin((2 * k + 1) * OMEGA * t) for k, c in enumerate(w))


def base(w):
    u = sp.sin(OMEGA * t)
    a, b, c = w
    return a * sp.tanh(BETA * u) / sp.tanh(BETA) + b * u + c * sp.asin(S * u) / sp.asin(S)


CASES = {
    "kFourier3": (fourier, [0.3, -1.0, 0.45]),
    "kFourier5Square": (fourier, [1.0, 1 / 3, 1 / 5, 1 / 7, 1 / 9]),
    "kBaseMixed": (base, [0.7, -0.2, 0.5]),
    "kBaseSquare": (base, [1.0, 0.0, 0.0]),
    "kBaseTriangle": (base, [0.0, 0.0, 1.0]),
}
TIMES = [0.0, 0.013, 0.1, 0.2345, 0.41, 0.5, 0.61803, 0.777, 0.9, 0.999999, -0.3, 1.7]


def peak(f):
    grid = np.linspace(0.0, PERIOD, 2**16, endpoint=False)
    values = np.abs(f(grid))
    best = values.max()
    h = grid[1] - grid[0]
    for i in np.nonzero((values >= np.roll(values, 1)) & (values >= np.roll(values, -1)))[0]:
        r = minimize_scalar(lambda x: -abs(f(x)), bounds=(grid[i] - h, grid[i] + h),
                            method="bounded", options={"xatol": 1e-14})
        best = max(best, -r.fun)
    return best


def main():
    for name, (make, w) in CASES.items():
        largest = max(abs(x) for x in w)
        z = make([sp.nsimplify(x / largest) for x in w]) if make is base else make(
            [x / largest for x in w])
        derivs = [sp.lambdify(t, sp.diff(z, t, d), "numpy") for d in range(3)]
        scale = AMPLITUDE / peak(derivs[0])
        print(f"// {name}: w = {w}, amplitude {AMPLITUDE} m, period {PERIOD} s")
        print(f"constexpr double {name}[][4] = {{")
        for fraction in TIMES:
            tt = fraction * PERIOD
            row = [tt] + [scale * float(f(tt)) for f in derivs]
            print("    {" + ", ".join(repr(x) for x in row) + "},")
        print("};")
        peaks = [scale * peak(f) for f in derivs]
        print(f"constexpr double {name}Peaks[3] = {{" + ", ".join(repr(x) for x in peaks) + "};")


if __name__ == "__main__":
    main()
