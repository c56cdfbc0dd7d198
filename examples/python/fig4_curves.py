"""Paper Fig. 4 from Python: the SNR of the WP update against the sampling magnitude, closed forms
(lines) and Monte-Carlo estimates with 95 % intervals (points) from snr.monte_carlo with a batched
numpy cost, for the shell and the Gaussian, on the bowl J(w) = |w|^2 at w0 = (1, 0) (docs/snr.md).

    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/fig4_curves.py OUT.png [SAMPLES]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import wpg  # noqa: E402
from wpg import snr  # noqa: E402

out = sys.argv[1]
samples = int(sys.argv[2]) if len(sys.argv) > 2 else 20000
n, w0 = 2, np.array([1.0, 0.0])
bowl = lambda w: np.einsum("ij,ij->i", w, w)  # noqa: E731  J(w) = |w|^2, a whole batch at once
magnitudes = np.geomspace(0.05, 2.5, 20)
fine = np.geomspace(0.05, 2.5, 200)
fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
for ax, name in zip(axes, ("shell", "gaussian")):
    for k, variance in enumerate([0.0, 0.13, 0.26, 0.39, 0.52, 0.65]):
        model = snr.QuadraticModel(dim=n, gradient_norm=2.0, curvature=2.0,
                                   noise_variance=variance)
        if name == "shell":
            exact = [snr.snr(snr.shell_update_power(model, m)) for m in fine]
            sampler = lambda m: wpg.ShellSampler(n, m)  # noqa: E731
        else:  # matched RMS magnitude: sigma sqrt(N) = m
            exact = [snr.snr(snr.gaussian_update_power(model, m / np.sqrt(n))) for m in fine]
            sampler = lambda m: wpg.GaussianSampler(n, m / np.sqrt(n))  # noqa: E731
        colour = f"C{k}"
        ax.plot(fine, exact, color=colour, lw=1, label=f"$\\sigma_v^2$ = {variance:g}")
        # The portable kernel: the same points on every CPU (docs/snr.md, "Kernels").
        estimates = [snr.monte_carlo(sampler(m), bowl, w0, samples=samples, seed=k + 1,
                                     noise_std=np.sqrt(variance), kernel="portable").snr
                     for m in magnitudes]
        ax.errorbar(magnitudes, [e.value for e in estimates],
                    yerr=[[e.value - e.low for e in estimates], [e.high - e.value for e in estimates]],
                    fmt="o", ms=3, color=colour, lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("RMS sampling magnitude")
    ax.set_title(f"{name} sampling, N = {n}")
axes[0].set_ylabel("SNR (paper eq. (5))")
axes[0].legend(fontsize=8)
fig.suptitle(f"Paper Fig. 4 from Python: lines closed forms, points monte_carlo ({samples} samples)")
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out)
