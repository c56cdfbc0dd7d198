// A RigInterface model with a closed-form reward, for testing Learner without MockPlate.
//
// The plate follows the setpoints exactly; the load cell reads a pure drag F_z = c z' and the
// rotation advances as x' = kappa |z'|. The cost-of-transport reward is then
//   m g r kappa <|z'|> / (c <z'^2>),
// paper eq. (17) with its constants made exact, which the triangle wave maximises at fixed
// amplitude and period. Faults, broken samples and exceptions can be injected at chosen runs.
#pragma once

#include <cmath>
#include <istream>
#include <ostream>
#include <set>
#include <span>

#include <wpg/wpg.hpp>

namespace wpg::testing {

class AnalyticRig {
 public:
  AnalyticRig() {
    m_info.sample_rate_hz = 200.0;
    m_info.plate_mass_kg = 0.5;
    m_info.lever_radius_m = 0.36;
  }

  const RigInfo& info() const noexcept { return m_info; }
  /// The rig's limits, to tighten in a test.
  RigLimits& limits() noexcept { return m_info.limits; }

  RigStatus run(std::span<const double> setpoints, const RunRequest& request,
                StrokeRecord& record) {
    check_trajectory(m_info, setpoints, request, m_held_z);
    ++m_runs;
    if (m_throw_at.contains(m_runs))
      throw IoError("injected: the link to the rig broke");
    if (m_unrecoverable_at.contains(m_runs)) {
      return RigFault{RigFaultCode::emergency_stop, false, "injected emergency stop"};
    }
    if (m_recoverable_at.contains(m_runs)) {
      return RigFault{RigFaultCode::timeout, true, "injected timeout"};
    }
    const auto n = static_cast<Index>(setpoints.size());
    const double fs = m_info.sample_rate_hz;
    record.resize(n * request.periods);
    record.sample_rate_hz = fs;
    record.period_s = request.period_s;
    record.periods = request.periods;
    record.start_time_s = m_time + request.settling_periods * request.period_s;
    for (Index p = 0; p < request.periods; ++p) {
      for (Index i = 0; i < n; ++i) {
        // Central difference of the periodic setpoints: the exact slope to O(h^2).
        const double v = (setpoints[static_cast<std::size_t>((i + 1) % n)] -
                          setpoints[static_cast<std::size_t>((i + n - 1) % n)]) *
                         fs / 2.0;
        const Index k = p * n + i;
        record.z_command_m(k) = setpoints[static_cast<std::size_t>(i)];
        record.z_measured_m(k) = setpoints[static_cast<std::size_t>(i)];
        record.force_n(k) = kDrag * v;
        record.x_rad(k) = m_angle;
        m_angle += kKappa * std::abs(v) / fs;
      }
    }
    if (m_broken_sample_at.contains(m_runs))
      record.force_n(n / 2) = std::nan("");
    m_time += (request.settling_periods + request.periods) * request.period_s;
    m_held_z = setpoints[0];
    return {};
  }

  RigStatus stop() {
    ++m_stops;
    return {};
  }

  void save(std::ostream& os) const {
    detail::write_scalar(os, "analytic_rig.time", m_time);
    detail::write_scalar(os, "analytic_rig.angle", m_angle);
    detail::write_scalar(os, "analytic_rig.held_z", m_held_z);
  }
  void load(std::istream& is) {
    m_time = detail::read_scalar(is, "analytic_rig.time");
    m_angle = detail::read_scalar(is, "analytic_rig.angle");
    m_held_z = detail::read_scalar(is, "analytic_rig.held_z");
  }

  /// The closed-form reward of one period of a waveform (see the file comment).
  template <PeriodicWaveform W>
  double reward_of(const W& z) const {
    double mean_abs = 0.0, mean_sq = 0.0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const double v = z.velocity(z.period() * (i + 0.5) / n);
      mean_abs += std::abs(v) / n;
      mean_sq += v * v / n;
    }
    return m_info.plate_mass_kg * 9.80665 * m_info.lever_radius_m * kKappa * mean_abs /
           (kDrag * mean_sq);
  }

  static constexpr double kDrag = 2.0;    // c [N s/m]
  static constexpr double kKappa = 40.0;  // rad of rotation per m of heave travel
  std::set<long> m_recoverable_at, m_unrecoverable_at, m_broken_sample_at, m_throw_at;
  long m_runs = 0;
  long m_stops = 0;

 private:
  RigInfo m_info;
  double m_time = 0.0;
  double m_angle = 0.0;
  double m_held_z = 0.0;
};

static_assert(RigInterface<AnalyticRig>);

}  // namespace wpg::testing
