// Your own policy and reward for wpg::Learner, as docs/guide.md ("Plug in your own parts") shows
// them: plain types that model the concepts, checked by a static_assert beside each.
// tests/test_learner_generic.cpp runs both through the Learner.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <string>
#include <string_view>

#include <wpg/wpg.hpp>

namespace own {

/// A policy: the symmetric spline stroke with P knot parameters instead of the paper's 5.
/// Knots at t = kT/(2P + 2) are 0, w1..wP, 0, -w1..-wP, so z(t + T/2) = -z(t); the spline is
/// scaled so that its exact peak |z| is the amplitude (only the direction of w matters).
template <int P>
class SymmetricSplineStroke {
 public:
  using Parameters = wpg::Vector<P>;
  using Waveform = wpg::SplineWaveform<2 * P + 2>;

  SymmetricSplineStroke(double amplitude_m, double period_s)
      : m_amplitude(amplitude_m), m_period(period_s) {}
  static constexpr wpg::Index dimension() { return P; }

  Waveform waveform(const Parameters& w) const {
    typename Waveform::Spline::Values knots = Waveform::Spline::Values::Zero();
    knots.template segment<P>(1) = w;  // the spline refuses a w that is not finite
    knots.template segment<P>(P + 2) = -w;
    typename Waveform::Spline z(m_period, knots);
    if (!(z.max_abs() > 0.0))
      throw wpg::InvalidArgument("SymmetricSplineStroke: w must be non-zero");
    z *= m_amplitude / z.max_abs();
    return Waveform(z);
  }

 private:
  double m_amplitude, m_period;
};
static_assert(wpg::Policy<SymmetricSplineStroke<3>>);

/// A reward: the mean forward speed r (x_end - x_start) / duration [m/s], one of the objectives
/// paper sec. 3.1 names, with the distance as its one diagnostic.
class MeanForwardSpeed {
 public:
  explicit MeanForwardSpeed(double lever_radius_m) : m_radius(lever_radius_m) {}
  static MeanForwardSpeed of_rig(const wpg::RigInfo& info) {
    return MeanForwardSpeed(info.lever_radius_m);
  }

  void score(const wpg::StrokeRecord& record, wpg::RewardResult& result) const {
    const wpg::Index n = record.size();
    for (wpg::Index i = 0; i < n; ++i) {
      if (!std::isfinite(record.x_rad(i))) {
        result.status = wpg::RewardStatus::invalid_record;
        result.detail = "MeanForwardSpeed: x_rad[" + std::to_string(i) + "] is not finite";
        return;
      }
    }
    if (n < 2) {
      result.status = wpg::RewardStatus::invalid_record;
      result.detail = "MeanForwardSpeed: the record spans no time";
      return;
    }
    const double distance = m_radius * (record.x_rad(n - 1) - record.x_rad(0));
    result.status = wpg::RewardStatus::ok;
    result.value = distance / (record.time(n - 1) - record.time(0));
    result.diagnostics[0] = distance;
  }
  static std::span<const std::string_view> diagnostic_names() {
    static constexpr std::array<std::string_view, 1> kNames{"distance_m"};
    return kNames;
  }

 private:
  double m_radius;
};
static_assert(wpg::RewardOfRig<MeanForwardSpeed>);

}  // namespace own
