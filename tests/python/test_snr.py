"""SNR closed forms and monte_carlo with a C++ and a batched Python cost."""

import numpy as np
import pytest

import wpg
from wpg import snr


def test_closed_forms():
    assert snr.noiseless_first_order_snr(5) == pytest.approx(3 / 4)  # 3 / (N - 1)
    assert snr.snr_from_phi(5, 1.0) == pytest.approx(4 / (4 * 2))  # (phi + 3) / ((N - 1)(phi + 1))
    model = snr.QuadraticModel(dim=5, gradient_norm=2.0, noise_variance=0.01)
    # Shell, first order: phi = (N + 2) sigma_v^2 / (r^2 |g|^2).
    assert snr.shell_phi(model, 0.1) == pytest.approx(7 * 0.01 / (0.01 * 4.0))
    power = snr.shell_update_power(model, 0.1)
    assert snr.snr(power) == pytest.approx(snr.snr_from_phi(5, snr.shell_phi(model, 0.1)))
    best = snr.optimal_shell(snr.QuadraticModel(dim=5, curvature=1.0, noise_variance=0.01))
    assert best.parameter == pytest.approx(np.sqrt(2 * 0.1 / 1.0))  # r* = sqrt(2 s / |h|)


def quadratic_model_and_cost(n=5):
    g = np.linspace(1.0, 2.0, n)
    model = snr.QuadraticModel(dim=n, gradient_norm=float(np.linalg.norm(g)), curvature=0.5,
                               noise_variance=0.04)
    return model, snr.QuadraticCost(np.zeros(n), g, curvature=0.5, value=1.0), g


def test_monte_carlo_contains_the_closed_form():
    model, cost, _ = quadratic_model_and_cost()
    sampler = wpg.ShellSampler(5, 0.3)
    result = snr.monte_carlo(sampler, cost, np.zeros(5), samples=200000, noise_std=0.2, seed=3,
                             threads=2)
    exact = snr.snr(snr.shell_update_power(model, 0.3))
    assert result.snr.low - result.snr.standard_error <= exact <= result.snr.high + result.snr.standard_error
    assert result.samples == 200000


def test_batched_python_cost_gives_the_cpp_result():
    _, cost, g = quadratic_model_and_cost()
    sampler = wpg.GaussianSampler(5, 0.2)
    kwargs = dict(samples=20000, noise_std=0.1, seed=11)
    cpp = snr.monte_carlo(sampler, cost, np.zeros(5), **kwargs)
    calls = []

    def batched(w):  # the same C++ arithmetic, called on every point at once
        calls.append((w.shape, w.flags.writeable))
        return cost(w)

    python = snr.monte_carlo(sampler, batched, np.zeros(5), threads=2, **kwargs)
    # One pass: the gradient's 10 points and J(w0), then every batch's samples (64 batches of
    # 313 or 312, under the 4096 of a block), each as one read-only view.
    assert calls == [((11, 5), False)] + [((313, 5), False)] * 32 + [((312, 5), False)] * 32
    assert python.snr.value == cpp.snr.value and python.power.parallel == cpp.power.parallel
    assert python.snr.standard_error == cpp.snr.standard_error
    # 100000 samples: batches of 1563 and 1562 rows; 10^6: 15625 or 15624, in blocks of 4096.
    calls.clear()
    snr.monte_carlo(sampler, batched, np.zeros(5), samples=10**6, noise_std=0.1, seed=11)
    assert [shape for shape, _ in calls[1:5]] == [(4096, 5)] * 3 + [(15625 - 3 * 4096, 5)]
    numpy = snr.monte_carlo(sampler, lambda w: 1.0 + w @ g + 0.25 * np.sum(w * w, axis=1),
                            np.zeros(5), **kwargs)
    assert numpy.snr.value == pytest.approx(cpp.snr.value, rel=1e-9)


def test_python_cost_errors_propagate():
    with pytest.raises(wpg.InvalidArgument, match=r"cost must return one value per row"):
        snr.monte_carlo(wpg.ShellSampler(3, 0.1), lambda w: w, np.zeros(3), samples=1000)

    def broken(w):
        raise KeyError("from the cost")

    with pytest.raises(KeyError, match="from the cost"):
        snr.monte_carlo(wpg.ShellSampler(3, 0.1), broken, np.zeros(3), samples=1000)


def test_variance_reduction_switches():
    model, cost, _ = quadratic_model_and_cost()
    sampler = wpg.GaussianSampler(5, 0.2)
    kwargs = dict(samples=50000, noise_std=0.2, seed=5)
    plain = snr.monte_carlo(sampler, cost, np.zeros(5), **kwargs)
    reduced = snr.monte_carlo(sampler, cost, np.zeros(5), exact_noise=True,
                              control_variates=True, **kwargs)
    exact = snr.snr(snr.gaussian_update_power(model, 0.2))
    assert plain.snr.low <= exact <= plain.snr.high
    # On a quadratic the Gaussian's estimate with exact noise and its 15 control variates is
    # exact (docs/snr.md, "Control variates from the sampler's moments"): the closed form to rounding, where the plain
    # estimate's standard error is 1 % of it.
    assert plain.snr.standard_error > 1e-3 * exact
    assert reduced.snr.value == pytest.approx(exact, rel=1e-12)
    assert reduced.snr.standard_error < 1e-12 * exact
    # The same value from a batched Python cost, to the bit, in the reduced modes too.
    python = snr.monte_carlo(sampler, lambda w: cost(w), np.zeros(5), exact_noise=True,
                             control_variates=True, **kwargs)
    assert python.snr.value == reduced.snr.value
    assert python.snr.standard_error == reduced.snr.standard_error


def test_kernels():
    model, cost, _ = quadratic_model_and_cost()
    sampler = wpg.ShellSampler(5, 0.3)
    kwargs = dict(samples=40000, noise_std=0.2, seed=7)
    exact = snr.snr(snr.shell_update_power(model, 0.3))
    portable = snr.monte_carlo(sampler, cost, np.zeros(5), kernel="portable", **kwargs)
    assert portable.kernel == "portable"
    assert portable.snr.low <= exact <= portable.snr.high
    # "automatic" takes the AVX-512 kernel where the CPU has it; its draws are others, its
    # interval as honest, and a Python cost gives its result to the bit as well.
    automatic = snr.monte_carlo(sampler, cost, np.zeros(5), **kwargs)
    assert automatic.kernel in ("portable", "avx512")
    assert automatic.snr.low <= exact <= automatic.snr.high
    python = snr.monte_carlo(sampler, lambda w: cost(w), np.zeros(5), **kwargs)
    assert python.snr.value == automatic.snr.value
    with pytest.raises(wpg.InvalidArgument, match=r'kernel must be "automatic", "portable" or '
                                                  r'"avx512" \(got "fast"\)'):
        snr.monte_carlo(sampler, cost, np.zeros(5), kernel="fast", **kwargs)
