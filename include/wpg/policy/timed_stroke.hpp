/// @file
/// @brief TimedStroke: a policy adaptor that learns the period T and the amplitude A of any
/// stroke along with its shape (paper sec. 6.1).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/policy/policy.hpp>

namespace wpg {

/// A closed interval [min, max] of a learned quantity.
struct Bounds {
  double min = 0.0;
  double max = 0.0;
};

/// The waveform `shape` played at period T and peak A instead of its own T0 and A0:
/// z(t) = (A / A0) shape(t T0 / T). Its exact peaks are the shape's, scaled: |z| by A / A0, |z'|
/// by (A / A0)(T0 / T), |z''| by (A / A0)(T0 / T)^2.
template <PeriodicWaveform W>
class TimedWaveform {
 public:
  TimedWaveform(W shape, double period_s, double amplitude_m)
      : m_shape(std::move(shape)),
        m_period(period_s),
        m_gain(amplitude_m / m_shape.amplitude()),
        m_time_scale(m_shape.period() / period_s) {}

  double operator()(double t) const { return m_gain * m_shape(t * m_time_scale); }
  double velocity(double t) const requires requires(const W& w) { w.velocity(t); }
  { return m_gain * m_time_scale * m_shape.velocity(t * m_time_scale); }
  double acceleration(double t) const requires requires(const W& w) { w.acceleration(t); }
  { return m_gain * m_time_scale * m_time_scale * m_shape.acceleration(t * m_time_scale); }

  double period() const noexcept { return m_period; }
  double amplitude() const { return m_gain * m_shape.amplitude(); }
  double peak_velocity() const { return m_gain * m_time_scale * m_shape.peak_velocity(); }
  double peak_acceleration() const {
    return m_gain * m_time_scale * m_time_scale * m_shape.peak_acceleration();
  }

 private:
  W m_shape;
  double m_period;
  double m_gain;
  double m_time_scale;
};

/// Parameters of TimedStroke.
struct TimedStrokeParams {
  /// The bounds of the learned period T [s]; empty: T is the stroke's own.
  std::optional<Bounds> period_s = std::nullopt;
  /// The bounds of the learned amplitude A [m]; empty: A is the stroke's own.
  std::optional<Bounds> amplitude_m = std::nullopt;
  /// The length in parameter space of a whole bound range: the coordinate of T is
  /// scale (T - min) / (max - min), and the same for A. Give it the norm of the stroke's shape
  /// parameters, |w0|: a sampling radius that is a fraction f of |w0| then turns the shape's
  /// direction by about f radians and moves T and A by about the fraction f of their ranges, so
  /// one radius serves shape and timing.
  double scale = 1.0;
  /// The played period is rounded to a whole number of samples at this rate [Hz] (the rig's),
  /// as a rig requires; 0: not rounded.
  double sample_rate_hz = 0.0;

  void validate() const {
    constexpr const char* kWho = "TimedStrokeParams";
    if (!period_s && !amplitude_m)
      detail::fail(kWho, "period_s and amplitude_m", "at least one set", "neither");
    for (const auto& [name, bounds] :
         {std::pair{"period_s", period_s}, {"amplitude_m", amplitude_m}}) {
      if (!bounds)
        continue;
      detail::require_positive(kWho, std::string(name) + ".min", bounds->min);
      if (!(bounds->max > bounds->min && std::isfinite(bounds->max)))
        detail::fail(kWho, std::string(name) + ".max",
                     "finite and > min = " + detail::to_text(bounds->min), bounds->max);
    }
    detail::require_positive(kWho, "scale", scale);
    detail::require_non_negative(kWho, "sample_rate_hz", sample_rate_hz);
    if (period_s && sample_rate_hz > 0.0) {
      for (const double bound : {period_s->min, period_s->max}) {
        const double n = bound * sample_rate_hz;
        if (std::abs(n - std::round(n)) > 1e-9 * n)
          detail::fail(kWho, "period_s bound * sample_rate_hz", "a whole number of samples", n);
      }
    }
  }
};

/// A policy adaptor that appends the period T and the amplitude A (either or both, within user
/// bounds) to the parameters of any stroke policy P: w = (shape parameters of P, u_T, u_A), with
/// u = scale (x - min) / (max - min) (TimedStrokeParams::scale says why). The waveform is P's
/// for the shape parameters played at T and A (TimedWaveform).
///
/// A candidate's u outside [0, scale] is projected onto it, as WeightPerturbation projects w
/// onto its box bounds: the trial plays the bound, never a T or A outside it. Give the optimiser
/// lower_bound() and upper_bound() so that w itself stays inside. The played T is then rounded
/// to a whole number of samples at `sample_rate_hz`. Keep the bounds inside the rig's limits
/// (period range, |z|); the safety envelope checks every candidate's peaks as for any stroke.
template <Policy P>
class TimedStroke {
 public:
  using Parameters = Vector<Dynamic>;
  /// The Learner logs the period and amplitude each trial played (TrialLog).
  static constexpr bool kLearnsTiming = true;
  using Waveform = TimedWaveform<decltype(std::declval<const P&>().waveform(
      std::declval<const typename P::Parameters&>()))>;

  /// Throws InvalidArgument naming a bad parameter.
  TimedStroke(P stroke, TimedStrokeParams params)
      : m_stroke(std::move(stroke)), m_params(std::move(params)) {
    m_params.validate();
  }

  const P& stroke() const noexcept { return m_stroke; }
  const TimedStrokeParams& params() const noexcept { return m_params; }
  /// The stroke's parameters, then one for each learned quantity.
  Index dimension() const noexcept { return m_stroke.dimension() + timing_dimension(); }

  /// The parameters of shape `shape`, period T and amplitude A (each ignored if not learned).
  /// Throws InvalidArgument for a T or A outside its bounds.
  Parameters parameters(const typename P::Parameters& shape, double period_s,
                        double amplitude_m) const {
    Parameters w(dimension());
    w.head(m_stroke.dimension()) = shape;
    Index i = m_stroke.dimension();
    for (const auto& [name, bounds, x] : {std::tuple{"period_s", m_params.period_s, period_s},
                                          {"amplitude_m", m_params.amplitude_m, amplitude_m}}) {
      if (!bounds)
        continue;
      if (!(x >= bounds->min && x <= bounds->max))
        detail::fail(
            "TimedStroke", name,
            "in [" + detail::to_text(bounds->min) + ", " + detail::to_text(bounds->max) + "]", x);
      w(i++) = m_params.scale * (x - bounds->min) / (bounds->max - bounds->min);
    }
    return w;
  }

  /// Box bounds for the optimiser: none on the shape, [0, scale] on each learned quantity.
  Parameters lower_bound() const {
    Parameters b = Parameters::Constant(dimension(), -std::numeric_limits<double>::infinity());
    b.tail(timing_dimension()).setZero();
    return b;
  }
  Parameters upper_bound() const {
    Parameters b = Parameters::Constant(dimension(), std::numeric_limits<double>::infinity());
    b.tail(timing_dimension()).setConstant(m_params.scale);
    return b;
  }

  /// The stroke of w's shape parameters at w's period and amplitude. Throws InvalidArgument for
  /// a w of the wrong size or not finite, and whatever P throws for its shape.
  Waveform waveform(const Parameters& w) const {
    if (w.size() != dimension())
      detail::fail("TimedStroke", "w size", "the dimension " + std::to_string(dimension()),
                   w.size());
    detail::require_all_finite("TimedStroke", "w", w);
    auto shape = m_stroke.waveform(w.head(m_stroke.dimension()));
    double T = shape.period();
    if (m_params.period_s) {
      T = value(*m_params.period_s, w(m_stroke.dimension()));
      if (m_params.sample_rate_hz > 0.0)
        T = std::round(T * m_params.sample_rate_hz) / m_params.sample_rate_hz;
    }
    const double A =
        m_params.amplitude_m ? value(*m_params.amplitude_m, w(dimension() - 1)) : shape.amplitude();
    return Waveform(std::move(shape), T, A);
  }

 private:
  Index timing_dimension() const noexcept {
    return (m_params.period_s ? 1 : 0) + (m_params.amplitude_m ? 1 : 0);
  }
  double value(const Bounds& bounds, double u) const {
    const double fraction = std::clamp(u / m_params.scale, 0.0, 1.0);
    return bounds.min + fraction * (bounds.max - bounds.min);
  }

  P m_stroke;
  TimedStrokeParams m_params;
};

}  // namespace wpg
