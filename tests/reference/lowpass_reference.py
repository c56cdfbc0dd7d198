#!/usr/bin/python3
"""Reference outputs of scipy.signal.filtfilt for tests/test_lowpass.cpp.

Run with /usr/bin/python3 (Debian's numpy and scipy); paste the printed arrays into the test.
The signal is the one the test builds: n = 200 samples at fs = 1000 Hz of
  x_i = sin(2 pi 7 t) + 0.5 cos(2 pi 90 t) + 3 t + (1 if i >= 120 else 0),  t = i / fs.
Each case is (order, cutoff_hz, padlen); filtfilt uses butter(order, cutoff, fs=fs) in (b, a)
form with padtype="odd" and lfilter_zi initial conditions (its defaults).
"""
import numpy as np
import scipy.signal as ss

fs = 1000.0
n = 200
t = np.arange(n) / fs
x = np.sin(2 * np.pi * 7 * t) + 0.5 * np.cos(2 * np.pi * 90 * t) + 3 * t + (np.arange(n) >= 120)

cases = [(4, 50.0, 15), (3, 120.0, 60), (2, 30.0, 199), (1, 10.0, 100)]
print(f"// scipy {__import__('scipy').__version__}, numpy {np.__version__}")
for order, fc, padlen in cases:
    b, a = ss.butter(order, fc, fs=fs)
    y = ss.filtfilt(b, a, x, padtype="odd", padlen=padlen)
    values = ", ".join(f"{v:.17g}" for v in y[::10])
    print(f"{{{order}, {fc}, {padlen}, {{{values}}}}},")
