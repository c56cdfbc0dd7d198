/// @file
/// @brief FourierStroke: a stroke of K odd harmonics (paper sec. 6.1), at fixed amplitude and
/// period.
#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/policy/policy.hpp>
#include <wpg/policy/smooth_peaks.hpp>
#include <wpg/policy/symmetric_stroke.hpp>

namespace wpg {

/// One period of z(t) = sum_k c_k sin((2k - 1) 2 pi t / T), k = 1..K: the waveform of
/// FourierStroke. A value type and a PeriodicWaveform, with z(t + T/2) = -z(t). The peaks of |z|,
/// |z'| and |z''| are computed once, at construction, by detail::smooth_peak() (bisected roots of
/// the next derivative: exact to rounding).
template <int K = Dynamic>
class FourierWaveform : public detail::SmoothWaveform<FourierWaveform<K>> {
 public:
  using Coefficients = Vector<K>;

  /// The waveform of coefficients `c` (c_1 of the fundamental first) and period `period_s`.
  FourierWaveform(double period_s, Coefficients c)
      : detail::SmoothWaveform<FourierWaveform>(period_s), m_c(std::move(c)) {
    this->find_peaks(16 * (2 * static_cast<int>(m_c.size()) - 1));
  }

  /// Scales z by s (its peaks by |s|).
  FourierWaveform& operator*=(double s) noexcept {
    m_c *= s;
    this->scale_peaks(s);
    return *this;
  }

  /// The coefficients c_k [m].
  const Coefficients& coefficients() const noexcept { return m_c; }

 private:
  friend class detail::SmoothWaveform<FourierWaveform>;

  /// The d-th time derivative, d = 0..3.
  double derivative(double t, int d) const noexcept {
    const double omega = 2.0 * std::numbers::pi / this->m_period;
    double sum = 0.0;
    for (Index k = 0; k < m_c.size(); ++k) {
      const double n = static_cast<double>(2 * k + 1) * omega;
      const double phase = n * t;
      const double wave = d % 2 == 0 ? std::sin(phase) : std::cos(phase);
      sum += m_c(k) * std::pow(n, d) * (d >= 2 ? -wave : wave);
    }
    return sum;
  }

  Coefficients m_c;
};

/// A Fourier-series stroke of K odd harmonics (paper sec. 6.1: "ruled out due to the difficulty
/// in representing ... square waves with a reasonable number of parameters"):
/// z(t) = s sum_k w_k sin((2k - 1) 2 pi t / T), k = 1..K, with the scale s > 0 such that the
/// exact peak |z| is the amplitude. Odd harmonics only, so z(t + T/2) = -z(t) as for the spline
/// stroke, and z(0) = 0 as its first knot.
///
/// Like SymmetricStroke, waveform(c w) == waveform(w) for every c > 0 (w is divided by its
/// largest |w_k| before the sum): learn with `WeightPerturbationParams::fixed_norm`.
/// K is a fixed number of harmonics, or Dynamic with the number given at construction.
template <int K = Dynamic>
class FourierStroke {
 public:
  using Parameters = Vector<K>;
  using Waveform = FourierWaveform<K>;

  /// A stroke of `harmonics` odd harmonics (K itself for a fixed K) with the amplitude and period
  /// of `params`. Throws InvalidArgument for bad params or a harmonics count that is not K (or,
  /// for Dynamic, not in [1, 64]).
  explicit FourierStroke(SymmetricStrokeParams params = {}, Index harmonics = K)
      : m_params(params), m_harmonics(harmonics) {
    m_params.validate();
    if (K != Dynamic ? harmonics != K : !(harmonics >= 1 && harmonics <= 64)) {
      detail::fail("FourierStroke", "harmonics",
                   K != Dynamic ? "K = " + std::to_string(K) : std::string("in [1, 64]"),
                   harmonics);
    }
  }

  const SymmetricStrokeParams& params() const noexcept { return m_params; }
  /// The number of parameters, K.
  Index dimension() const noexcept { return m_harmonics; }

  /// The waveform for parameters w. Only the direction of w matters, at any finite scale.
  /// Throws InvalidArgument if w is not finite, zero or not of size K.
  Waveform waveform(const Parameters& w) const {
    constexpr const char* kWho = "FourierStroke";
    if (w.size() != m_harmonics)
      detail::fail(kWho, "w size", "the number of harmonics " + std::to_string(m_harmonics),
                   w.size());
    detail::require_all_finite(kWho, "w", w);
    const double largest = w.cwiseAbs().maxCoeff();
    if (!(largest > 0.0))
      detail::fail(kWho, "w", "non-zero", w.norm());
    Waveform z(m_params.period_s, w / largest);
    z *= m_params.amplitude_m / z.amplitude();
    return z;
  }

  /// Presets. The square wave's series, w_k = 1 / (2k - 1) (without the smoothing of
  /// BaseWaveformStroke: at small K it rings).
  Parameters square() const {
    Parameters w(m_harmonics);
    for (Index k = 0; k < m_harmonics; ++k)
      w(k) = 1.0 / static_cast<double>(2 * k + 1);
    return w;
  }
  /// The fundamental alone: a sine.
  Parameters sine() const {
    Parameters w = Parameters::Zero(m_harmonics);
    w(0) = 1.0;
    return w;
  }
  /// The triangle wave's series, w_k = (-1)^(k-1) / (2k - 1)^2.
  Parameters triangle() const {
    Parameters w(m_harmonics);
    for (Index k = 0; k < m_harmonics; ++k)
      w(k) = (k % 2 == 0 ? 1.0 : -1.0) / static_cast<double>((2 * k + 1) * (2 * k + 1));
    return w;
  }

 private:
  SymmetricStrokeParams m_params;
  Index m_harmonics;
};

static_assert(PeriodicWaveform<FourierWaveform<3>>);
static_assert(Policy<FourierStroke<3>>);
static_assert(Policy<FourierStroke<>>);

}  // namespace wpg
