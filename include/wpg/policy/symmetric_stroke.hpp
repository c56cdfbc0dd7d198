/// @file
/// @brief The paper's stroke policy (sec. 3.2): a 13-knot symmetric periodic cubic spline with
/// five parameters, at fixed amplitude and period.
#pragma once

#include <cmath>
#include <numbers>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/policy/periodic_cubic_spline.hpp>
#include <wpg/policy/policy.hpp>

namespace wpg {

/// Parameters of SymmetricStroke.
struct SymmetricStrokeParams {
  /// Peak heave |z| of every waveform [m]. The default is a few centimetres, the scale of the
  /// heave amplitudes of Vandenberghe et al. (2004) on this rig.
  double amplitude_m = 0.03;
  /// Period T of one flap [s]; the paper's online trials are one 1-second flap (sec. 6.3).
  double period_s = 1.0;

  void validate() const {
    detail::require_positive("SymmetricStrokeParams", "amplitude_m", amplitude_m);
    detail::require_positive("SymmetricStrokeParams", "period_s", period_s);
  }
};

/// One period of heave motion z(t) given by a periodic cubic spline of K knots, as
/// SymmetricStroke::waveform() (K = 12, StrokeWaveform) and other spline strokes produce it. A
/// value type and a PeriodicWaveform: `z(t)` is the position [m], `z.velocity(t)` [m/s] and
/// `z.acceleration(t)` [m/s^2], periodic in t, with exact peaks. Never allocates for a fixed K.
template <int K>
class SplineWaveform {
 public:
  using Spline = PeriodicCubicSpline<K>;

  explicit SplineWaveform(const Spline& spline) : m_spline(spline) {}

  double operator()(double t) const noexcept { return m_spline(t); }
  double velocity(double t) const noexcept { return m_spline.derivative(t); }
  double acceleration(double t) const noexcept { return m_spline.second_derivative(t); }

  double period() const noexcept { return m_spline.period(); }
  /// Exact peak |z| [m]: the stroke's amplitude to rounding, for a scaled stroke.
  double amplitude() const noexcept { return m_spline.max_abs(); }
  /// Exact peak |z'| [m/s].
  double peak_velocity() const noexcept { return m_spline.max_abs_derivative(); }
  /// Exact peak |z''| [m/s^2].
  double peak_acceleration() const noexcept { return m_spline.max_abs_second_derivative(); }

  const Spline& spline() const noexcept { return m_spline; }

 private:
  Spline m_spline;
};

/// The waveform of SymmetricStroke: 12 knots per period.
using StrokeWaveform = SplineWaveform<12>;

/// The heave policy of paper sec. 3.2 and Fig. 3.
///
/// Thirteen knots at t = kT/12, k = 0..12 (knots 1..13 in the paper's counting): knots 1, 7 and
/// 13 are zero, knots 2..6 are w1..w5 and knots 8..12 are -w1..-w5, so the down-stroke mirrors
/// the up-stroke, z(t + T/2) = -z(t). The periodic cubic spline through them is then scaled so
/// that its exact peak |z| equals the amplitude.
///
/// Because of that scaling, waveform(c w) == waveform(w) for every c > 0: only the direction of
/// w matters (c < 0 mirrors z, which is the same stroke shifted by half a period). The gradient
/// of any reward of the waveform is therefore orthogonal to w, and each WP step lengthens w,
/// which shrinks a fixed perturbation relative to it. Learn with
/// `WeightPerturbationParams::fixed_norm` set (e.g. to |w0|) so that w stays on a sphere and
/// the sampling magnitude keeps its meaning as a fraction of |w|.
class SymmetricStroke {
 public:
  static constexpr int kParameters = 5;
  /// Knots per period (the 13th knot is the 1st one again).
  static constexpr int kKnots = 12;
  using Parameters = Vector<kParameters>;

  explicit SymmetricStroke(SymmetricStrokeParams params = {}) : m_params(params) {
    m_params.validate();
  }

  const SymmetricStrokeParams& params() const noexcept { return m_params; }
  /// The number of parameters, kParameters.
  static constexpr Index dimension() noexcept { return kParameters; }

  /// The 12 knot values per period (z at t = kT/12, k = 0..11) before scaling.
  static Vector<kKnots> knot_values(const Parameters& w) noexcept {
    Vector<kKnots> y;
    y(0) = 0.0;
    y(6) = 0.0;
    y.segment<kParameters>(1) = w;
    y.segment<kParameters>(7) = -w;
    return y;
  }

  /// The waveform for parameters w. Only the direction of w matters, at any finite scale.
  /// Throws InvalidArgument if w is not finite or is zero.
  StrokeWaveform waveform(const Parameters& w) const {
    constexpr const char* kWho = "SymmetricStroke";
    detail::require_all_finite(kWho, "w", w);
    const double largest = w.cwiseAbs().maxCoeff();
    if (!(largest > 0.0))
      detail::fail(kWho, "w", "non-zero", w.norm());
    StrokeWaveform::Spline spline(m_params.period_s, knot_values(w));
    double factor = m_params.amplitude_m / spline.max_abs();
    if (!(std::isfinite(factor) && factor > 0.0)) {
      // w so small or so large that A / peak over- or underflows: fit w / max|w_i| instead
      // (every other w keeps the bits it has always had).
      spline = StrokeWaveform::Spline(m_params.period_s, knot_values(w / largest));
      factor = m_params.amplitude_m / spline.max_abs();
    }
    spline *= factor;
    return StrokeWaveform(spline);
  }

  /// Presets, each with peak knot value 1. All knots at 1: a smoothed square wave.
  static Parameters square() noexcept { return Parameters::Ones(); }
  /// Knots on sin(2 pi k / 12): a sine.
  static Parameters sine() noexcept {
    Parameters w;
    for (int k = 1; k <= kParameters; ++k)
      w(k - 1) = std::sin(2.0 * std::numbers::pi * k / 12.0);
    return w;
  }
  /// Knots on the triangle wave with corners at T/4 and 3T/4.
  static Parameters triangle() noexcept {
    Parameters w;
    w << 1.0 / 3.0, 2.0 / 3.0, 1.0, 2.0 / 3.0, 1.0 / 3.0;
    return w;
  }

 private:
  SymmetricStrokeParams m_params;
};

static_assert(PeriodicWaveform<StrokeWaveform>);
static_assert(Policy<SymmetricStroke>);

}  // namespace wpg
