"""Strokes, the spline, the envelope, StrokeRecord from numpy and the cost of transport."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import wpg


def test_spline_is_scipys_periodic_cubic_spline():
    values = np.array([0.0, 0.7, 1.0, -0.2, -0.9, 0.3])
    period = 2.0
    spline = wpg.PeriodicCubicSpline(period, values)
    knots = np.arange(len(values) + 1) * period / len(values)
    reference = CubicSpline(knots, np.append(values, values[0]), bc_type="periodic")
    t = np.linspace(-1.0, 5.0, 1001)  # also beyond one period
    np.testing.assert_allclose(spline(t), reference(t % period), atol=1e-14)
    np.testing.assert_allclose(spline.derivative(t), reference(t % period, 1), atol=1e-13)
    np.testing.assert_allclose(spline.second_derivative(t), reference(t % period, 2), atol=1e-12)
    assert spline(0.3) == pytest.approx(float(reference(0.3)), abs=1e-14)
    dense = np.linspace(0.0, period, 200001)
    assert spline.max_abs() == pytest.approx(np.abs(reference(dense)).max(), rel=1e-9)
    assert spline.max_abs_derivative() == pytest.approx(np.abs(reference(dense, 1)).max(), rel=1e-8)


def test_stroke_waveform_has_the_exact_amplitude_and_symmetry():
    stroke = wpg.SymmetricStroke(amplitude_m=0.02, period_s=0.5)
    z = stroke.waveform(wpg.SymmetricStroke.sine())
    t = np.linspace(0.0, 0.5, 5001)
    assert z.amplitude() == pytest.approx(0.02, rel=1e-15)
    assert np.abs(z(t)).max() <= 0.02 * (1 + 1e-15)
    np.testing.assert_allclose(z(t + 0.25), -z(t), atol=1e-15)  # z(t + T/2) = -z(t)
    assert z(t).shape == t.shape
    assert z(np.zeros((2, 3))).shape == (2, 3)
    np.testing.assert_allclose(z.velocity(t), np.gradient(z(t), t), atol=2e-4)
    assert z.peak_velocity() == pytest.approx(np.abs(z.velocity(t)).max(), rel=1e-4)
    assert stroke.knot_values(np.arange(1.0, 6.0))[7:].tolist() == [-1, -2, -3, -4, -5]


def test_envelope_names_the_broken_limit():
    z = wpg.SymmetricStroke(amplitude_m=0.03).waveform(wpg.SymmetricStroke.square())
    assert wpg.SafetyEnvelope().check(z) is None
    tight = wpg.SafetyEnvelope(wpg.SafetyEnvelopeParams(max_abs_velocity_m_s=0.1))
    violation = tight.check(z)
    assert violation.quantity == "|z'|" and violation.limit == 0.1
    assert violation.value == pytest.approx(z.peak_velocity())
    assert violation.message().startswith("peak |z'| ")


def damper_record(periods=3, rate=1000.0, period=1.0, amplitude=0.02, damping=5.0, omega=0.4):
    """z = A sin(2 pi t / T), F = c dz/dt, x = Omega t: E = c A^2 w^2 T / 2 per period."""
    t = np.arange(int(round(periods * period * rate))) / rate
    w = 2 * np.pi / period
    z = amplitude * np.sin(w * t)
    return wpg.StrokeRecord(z, z.copy(), omega * t, damping * amplitude * w * np.cos(w * t),
                            sample_rate_hz=rate, period_s=period, periods=periods)


def test_cost_of_transport_breakdown_is_the_closed_form():
    record = damper_record()
    params = wpg.CostOfTransportParams(lowpass_cutoff_hz=0.0, tare=wpg.TareMode.none,
                                       plate_mass_kg=0.5, lever_radius_m=0.36)
    result = wpg.CostOfTransport(params).evaluate(record)
    w = 2 * np.pi
    per_period = 5.0 * 0.02**2 * w**2 / 2
    assert result.status == wpg.CostOfTransportStatus.ok
    assert result.window.periods == 3
    np.testing.assert_allclose(result.period_energy_j, per_period, rtol=1e-4)
    np.testing.assert_allclose(result.period_distance_m, 0.36 * 0.4, rtol=1e-9)
    assert result.energy_j == pytest.approx(3 * per_period, rel=1e-4)
    weight = 0.5 * 9.80665
    assert result.weight_n == pytest.approx(weight)
    assert result.reward() == pytest.approx(weight * 3 * 0.144 / (3 * per_period), rel=1e-4)
    assert result.cost() == pytest.approx(1 / result.reward())
    assert wpg.cost_of_transport(2.0, 4.0, 0.5) == 1.0


def test_stroke_record_signals_are_views_and_validate_names_the_problem():
    record = damper_record()
    view = record.force_n
    view[0] = 123.0
    assert record.force_n[0] == 123.0  # a view of the record's storage
    record.x_rad = np.zeros(5)
    with pytest.raises(wpg.InvalidArgument, match="x_rad length must be equal to z_measured_m's"):
        record.validate()
