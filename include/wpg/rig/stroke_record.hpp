/// @file
/// @brief StrokeRecord: what a rig measured during one trial.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>

namespace wpg {

/// The sampled signals of one trial, in SI units, plus the metadata needed to cut them into whole
/// periods. A rig fills one record per trial; reusing the same record across trials reuses its
/// storage, so a running loop does not allocate.
///
/// Sample i was taken at `time_s[i]` if `time_s` is non-empty, otherwise at
/// `start_time_s + i / sample_rate_hz`.
struct StrokeRecord {
  /// Nominal sampling rate f_s > 0 [Hz].
  double sample_rate_hz = 1000.0;
  /// Time of sample 0 when `time_s` is empty [s].
  double start_time_s = 0.0;
  /// Period T of the commanded stroke [s].
  double period_s = 1.0;
  /// Number of whole periods the record is meant to hold (after any settling periods).
  int periods = 1;
  /// Sample times [s], strictly increasing; empty for uniform sampling at `sample_rate_hz`.
  Eigen::VectorXd time_s;
  /// Commanded heave position z_c [m].
  Eigen::VectorXd z_command_m;
  /// Heave position z measured by the encoder [m].
  Eigen::VectorXd z_measured_m;
  /// Rotation angle x of the plate measured by the encoder [rad].
  Eigen::VectorXd x_rad;
  /// Vertical force F_z measured by the load cell [N].
  Eigen::VectorXd force_n;

  /// Number of samples.
  Index size() const noexcept { return z_measured_m.size(); }

  /// Time of sample i [s].
  double time(Index i) const noexcept {
    return time_s.size() != 0 ? time_s(i) : start_time_s + static_cast<double>(i) / sample_rate_hz;
  }

  /// Sets every signal to n samples (reusing storage when the size is unchanged) and clears
  /// `time_s`, selecting uniform sampling.
  void resize(Index n) {
    time_s.resize(0);
    z_command_m.resize(n);
    z_measured_m.resize(n);
    x_rad.resize(n);
    force_n.resize(n);
  }

  /// Sets the metadata of a uniformly sampled record of `periods` periods of `period_s` at
  /// `sample_rate_hz`, and sizes every signal for them (resize()). The rig calls it before it
  /// moves, once it has checked that a period is a whole number of samples.
  void prepare(double rate_hz, double period, int period_count) {
    const auto per_period = static_cast<Index>(std::round(period * rate_hz));
    resize(per_period * period_count);
    sample_rate_hz = rate_hz;
    period_s = period;
    periods = period_count;
  }

  /// Throws InvalidArgument naming the first problem: bad metadata, signals of unequal length,
  /// the first non-finite sample, the first non-increasing time, or fewer samples than
  /// `periods` whole periods.
  void validate() const {
    constexpr const char* kWho = "StrokeRecord";
    detail::require_positive(kWho, "sample_rate_hz", sample_rate_hz);
    detail::require_finite(kWho, "start_time_s", start_time_s);
    detail::require_positive(kWho, "period_s", period_s);
    if (periods < 1)
      detail::fail(kWho, "periods", ">= 1", periods);
    const Index n = size();
    const auto check_length = [&](const char* name, const Eigen::VectorXd& v) {
      if (v.size() != n) {
        detail::fail(kWho, std::string(name) + " length",
                     "equal to z_measured_m's length " + std::to_string(n), v.size());
      }
    };
    check_length("z_command_m", z_command_m);
    check_length("x_rad", x_rad);
    check_length("force_n", force_n);
    if (time_s.size() != 0)
      check_length("time_s", time_s);
    detail::require_all_finite(kWho, "time_s", time_s);
    detail::require_all_finite(kWho, "z_command_m", z_command_m);
    detail::require_all_finite(kWho, "z_measured_m", z_measured_m);
    detail::require_all_finite(kWho, "x_rad", x_rad);
    detail::require_all_finite(kWho, "force_n", force_n);
    for (Index i = 1; i < time_s.size(); ++i) {
      if (!(time_s(i) > time_s(i - 1))) {
        detail::fail(kWho, "time_s[" + std::to_string(i) + "]",
                     "> time_s[" + std::to_string(i - 1) + "] = " + detail::to_text(time_s(i - 1)),
                     time_s(i));
      }
    }
    // The samples must span the requested periods, to within one sample interval.
    const double needed = periods * period_s;
    const double spanned = n >= 2 ? time(n - 1) - time(0) + 1.0 / sample_rate_hz : 0.0;
    if (!(spanned >= needed * (1.0 - 1e-9))) {
      detail::fail(kWho, "duration",
                   "at least periods * period_s = " + detail::to_text(needed) +
                       " s; record more samples or lower `periods`",
                   spanned);
    }
  }
};

}  // namespace wpg
