/// @file
/// @brief BaseWaveformStroke: a weighted sum of a smoothed square, a sine and a smoothed
/// triangle (paper sec. 6.1), at fixed amplitude and period.
#pragma once

#include <cmath>
#include <numbers>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/policy/policy.hpp>
#include <wpg/policy/smooth_peaks.hpp>
#include <wpg/policy/symmetric_stroke.hpp>

namespace wpg {

/// One period of z(t) = f(u), u = sin(2 pi t / T), with
///
///     f(u) = a tanh(beta u) / tanh(beta) + b u + c asin(s u) / asin(s),
///
/// the waveform of BaseWaveformStroke. Each base waveform is a smooth odd function of the sine,
/// with peak 1 at t = T/4, so z(t + T/2) = -z(t) and z(T/2 - t) = z(t):
/// - the smoothed square tanh(beta u) / tanh(beta), beta = kSquareSharpness = 2.5: the square
///   wave sign(u) as beta grows; 2.5 gives it the peak |z''| of SymmetricStroke::square() to
///   within 10 %;
/// - the sine u;
/// - the smoothed triangle asin(s u) / asin(s), s = kTriangleSharpness = 0.98: for s = 1 exactly
///   the triangle wave (2 / pi) asin(sin(2 pi t / T)), whose corners s < 1 rounds off.
/// A value type and a PeriodicWaveform; the peaks of |z|, |z'| and |z''| are computed once, at
/// construction, by detail::smooth_peak() (exact to rounding).
class BaseWaveform : public detail::SmoothWaveform<BaseWaveform> {
 public:
  static constexpr double kSquareSharpness = 2.5;
  static constexpr double kTriangleSharpness = 0.98;

  /// The waveform of weights (a, b, c) = w of the square, the sine and the triangle, over
  /// `period_s`.
  BaseWaveform(double period_s, const Vector<3>& w) : SmoothWaveform(period_s), m_w(w) {
    find_peaks(kCells);
  }

  /// The weights (a, b, c) [m].
  const Vector<3>& weights() const noexcept { return m_w; }

  /// Scales z by s (its peaks by |s|).
  BaseWaveform& operator*=(double s) noexcept {
    m_w *= s;
    scale_peaks(s);
    return *this;
  }

 private:
  friend class detail::SmoothWaveform<BaseWaveform>;

  /// Cells per half period for detail::smooth_peak(): the triangle's rounded corner, the
  /// narrowest feature, spans about T/30.
  static constexpr int kCells = 512;

  /// The d-th time derivative, d = 0..3, by the chain rule through u = sin(omega t).
  double derivative(double t, int d) const noexcept {
    const double omega = 2.0 * std::numbers::pi / m_period;
    const double u = std::sin(omega * t);
    const double u1 = omega * std::cos(omega * t);  // u', u'' = -omega^2 u, u''' = -omega^2 u'
    const double w2 = omega * omega;
    // f and its derivatives in u, f_j = d^j f / du^j.
    constexpr double beta = kSquareSharpness, s = kTriangleSharpness;
    const double tau = std::tanh(beta * u), sech2 = 1.0 - tau * tau;
    const double square_norm = 1.0 / std::tanh(beta), triangle_norm = 1.0 / std::asin(s);
    const double q = 1.0 - s * s * u * u;
    const double f[4] = {
        m_w(0) * square_norm * tau + m_w(1) * u + m_w(2) * triangle_norm * std::asin(s * u),
        m_w(0) * square_norm * beta * sech2 + m_w(1) + m_w(2) * triangle_norm * s / std::sqrt(q),
        m_w(0) * square_norm * -2.0 * beta * beta * tau * sech2 +
            m_w(2) * triangle_norm * s * s * s * u / (q * std::sqrt(q)),
        m_w(0) * square_norm * -2.0 * beta * beta * beta * sech2 * (1.0 - 3.0 * tau * tau) +
            m_w(2) * triangle_norm * s * s * s * (1.0 + 2.0 * s * s * u * u) /
                (q * q * std::sqrt(q))};
    switch (d) {
      case 0:
        return f[0];
      case 1:
        return f[1] * u1;
      case 2:
        return f[2] * u1 * u1 - f[1] * w2 * u;
      default:
        return f[3] * u1 * u1 * u1 - 3.0 * f[2] * u1 * w2 * u - f[1] * w2 * u1;
    }
  }

  Vector<3> m_w;
};

/// The sum of base waveforms of paper sec. 6.1 ("shown to learn well, but ... too
/// restrictive"): three weights w = (a, b, c) of a smoothed square, a sine and a smoothed
/// triangle (BaseWaveform defines the smoothing), z = s (a square + b sine + c triangle), with
/// the scale s > 0 such that the exact peak |z| is the amplitude. z(t + T/2) = -z(t) as for the
/// spline stroke.
///
/// Like SymmetricStroke, waveform(c w) == waveform(w) for every c > 0 (w is divided by its
/// largest |w_i| first): learn with `WeightPerturbationParams::fixed_norm`.
class BaseWaveformStroke {
 public:
  static constexpr int kParameters = 3;
  using Parameters = Vector<kParameters>;
  using Waveform = BaseWaveform;

  explicit BaseWaveformStroke(SymmetricStrokeParams params = {}) : m_params(params) {
    m_params.validate();
  }

  const SymmetricStrokeParams& params() const noexcept { return m_params; }
  /// The number of parameters, kParameters.
  static constexpr Index dimension() noexcept { return kParameters; }

  /// The waveform for parameters w. Only the direction of w matters, at any finite scale.
  /// Throws InvalidArgument if w is not finite or is zero.
  Waveform waveform(const Parameters& w) const {
    constexpr const char* kWho = "BaseWaveformStroke";
    detail::require_all_finite(kWho, "w", w);
    const double largest = w.cwiseAbs().maxCoeff();
    if (!(largest > 0.0))
      detail::fail(kWho, "w", "non-zero", w.norm());
    Waveform z(m_params.period_s, w / largest);
    z *= m_params.amplitude_m / z.amplitude();
    return z;
  }

  /// Presets: each base waveform alone.
  static Parameters square() noexcept { return {1.0, 0.0, 0.0}; }
  static Parameters sine() noexcept { return {0.0, 1.0, 0.0}; }
  static Parameters triangle() noexcept { return {0.0, 0.0, 1.0}; }

 private:
  SymmetricStrokeParams m_params;
};

static_assert(PeriodicWaveform<BaseWaveform>);
static_assert(Policy<BaseWaveformStroke>);

}  // namespace wpg
