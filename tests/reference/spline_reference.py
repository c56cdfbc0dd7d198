#!/usr/bin/env python3
"""Reference values for tests/test_spline.cpp from scipy's periodic cubic spline.

Run with Debian's interpreter: /usr/bin/python3 tests/reference/spline_reference.py
It prints C++ initialiser lists of (t, S(t), S'(t), S''(t)) for the knot sets used by the test.
"""
import numpy as np
from scipy.interpolate import CubicSpline

CASES = {
    # 12 knots over T = 1 s: the SymmetricStroke layout with w = (0.2, 0.9, 1.0, 0.4, -0.3).
    "kStroke": (1.0, [0.0, 0.2, 0.9, 1.0, 0.4, -0.3, 0.0, -0.2, -0.9, -1.0, -0.4, 0.3]),
    # 7 irregular knots over T = 2.5 s (exercises the dynamic-size spline).
    "kIrregular": (2.5, [0.3, -1.1, 0.4, 2.0, 0.0, -0.6, 0.9]),
}
TIMES = [0.0, 0.013, 0.1, 0.2345, 0.41, 0.5, 0.61803, 0.777, 0.9, 0.999999]


def main():
    for name, (period, knots) in CASES.items():
        n = len(knots)
        t_knots = np.linspace(0.0, period, n + 1)
        spline = CubicSpline(t_knots, knots + [knots[0]], bc_type="periodic")
        print(f"// {name}: period {period}, knots {knots}")
        print(f"constexpr double {name}[][4] = {{")
        for fraction in TIMES + [-0.3, 1.7]:
            t = fraction * period
            tt = np.mod(t, period)
            print(f"    {{{t!r}, {float(spline(tt))!r}, {float(spline(tt, 1))!r}, "
                  f"{float(spline(tt, 2))!r}}},")
        print("};")


if __name__ == "__main__":
    main()
