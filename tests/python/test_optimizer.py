"""Rng, samplers, baselines and WeightPerturbation ask/tell with save/load."""

import copy

import numpy as np
import pytest

import wpg


def test_rng_state_is_exact_text_and_round_trips():
    rng = wpg.Rng(42)
    for _ in range(10):
        rng()
    state = rng.state
    assert len(state.split()) == 4 and all(int(w) < 2**64 for w in state.split())
    ahead = [rng() for _ in range(5)]
    again = wpg.Rng.from_state(state)
    assert [again() for _ in range(5)] == ahead
    assert again == rng
    other = wpg.Rng()
    other.state = state
    assert other != rng and copy.copy(rng) == rng


def test_rng_matches_the_xoshiro256pp_reference():
    # SplitMix64 seeding then xoshiro256++, computed here in Python from the published algorithms.
    mask = 2**64 - 1
    x, s = 7, []
    for _ in range(4):
        x = (x + 0x9E3779B97F4A7C15) & mask
        z = x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        s.append(z ^ (z >> 31))
    rotl = lambda v, k: ((v << k) | (v >> (64 - k))) & mask
    expected = []
    for _ in range(8):
        expected.append((rotl((s[0] + s[3]) & mask, 23) + s[0]) & mask)
        t = (s[1] << 17) & mask
        s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3]; s[2] ^= t; s[3] = rotl(s[3], 45)
    rng = wpg.Rng(7)
    assert [rng() for _ in range(8)] == expected


def test_shell_draws_have_the_radius_and_isotropic_moments():
    sampler, rng = wpg.ShellSampler(5, 0.3), wpg.Rng(1)
    z = np.array([sampler(rng) for _ in range(20000)])
    np.testing.assert_allclose(np.linalg.norm(z, axis=1), 0.3, rtol=1e-14)
    # E[z_i^2] = r^2 / N; the standard error of the mean of z_i^2 over 20000 draws is < 1 %.
    np.testing.assert_allclose((z**2).mean(axis=0), 0.09 / 5, rtol=0.05)
    assert sampler.component_variance() == pytest.approx(0.09 / 5)


def test_gaussian_draws_have_sigma_and_antithetic_mirrors():
    rng = wpg.Rng(3)
    z = np.array([wpg.GaussianSampler(4, 2.0).draw(rng) for _ in range(20000)])
    np.testing.assert_allclose(z.std(axis=0), 2.0, rtol=0.03)
    pair = wpg.Antithetic(wpg.GaussianSampler(4, 2.0))
    first = pair(rng)
    assert pair.mirror_pending
    np.testing.assert_array_equal(pair(rng), -first)


def test_ask_tell_is_the_update_of_paper_eq_2():
    w0 = np.array([1.0, -0.5, 0.25])
    wp = wpg.WeightPerturbation(w0, wpg.GaussianSampler(3, 0.1), wpg.ConstantBaseline(0.5),
                                learning_rate=0.2)
    rng = wpg.Rng(9)
    w = w0.copy()
    for _ in range(50):
        candidate = wp.ask(rng)
        np.testing.assert_array_equal(wp.ask(rng), candidate)  # idempotent until tell
        z = candidate - w
        j = float(candidate @ candidate)
        wp.tell(j)
        w = w - 0.2 * (j - 0.5) * z  # minimise: dw = -eta (J - b) z
        np.testing.assert_allclose(wp.parameters, w, rtol=1e-13, atol=1e-15)
    assert wp.trials == 50 and wp.updates == 50 and wp.last_baseline == 0.5


def test_evaluated_baseline_asks_for_w_first():
    wp = wpg.WeightPerturbation(np.ones(2), wpg.ShellSampler(2, 0.1), wpg.EvaluatedBaseline())
    rng = wpg.Rng(1)
    np.testing.assert_array_equal(wp.ask(rng), np.ones(2))
    assert wp.pending == "center"
    wp.tell(2.0)
    assert wp.pending == "none"
    assert np.linalg.norm(wp.ask(rng) - 1.0) == pytest.approx(0.1)
    assert wp.pending == "perturbed"


def test_save_load_resumes_bit_for_bit():
    def make():
        return wpg.WeightPerturbation(np.full(5, 0.2), wpg.Antithetic(wpg.ShellSampler(5, 0.05)),
                                      learning_rate=0.3, fixed_norm=1.0, goal=wpg.Goal.maximize)

    def cost(w):
        return -float(np.sum((w - 0.3) ** 2))

    a, rng = make(), wpg.Rng(5)
    for _ in range(7):
        a.tell(cost(a.ask(rng)))
    a.ask(rng)  # a pending candidate and half an antithetic pair are state too
    text, state = a.save(), rng.state
    b, rng_b = make(), wpg.Rng.from_state(state)
    b.load(text)
    for _ in range(20):
        a.tell(cost(a.ask(rng)))
        b.tell(cost(b.ask(rng_b)))
    np.testing.assert_array_equal(a.parameters, b.parameters)
    assert a.save() == b.save()


def test_stroke_optimizer_is_wpg_learns():
    wp = wpg.StrokeLearningParams().shell_optimizer(wpg.SymmetricStroke.square())
    np.testing.assert_allclose(np.linalg.norm(wp.parameters), np.sqrt(5.0), rtol=1e-15)
    rng = wpg.Rng(1)
    assert np.linalg.norm(wp.ask(rng) - wp.parameters) == pytest.approx(0.1 * np.sqrt(5.0))
