/// @file
/// @brief RigInterface: what a learner needs from a rig that runs periodic heave trajectories.
///
/// The concept is transport-neutral: a simulated plate (MockPlate) and a driver that talks to
/// real hardware over TCP or a serial line both model it. It borrows two rules from widely used
/// interfaces:
/// - from ros2_control's hardware_interface lifecycle, that a rig reports what it is (its limits)
///   before it moves, that a command is checked before it reaches the actuators, and that an
///   error moves the hardware to a safe state from which it can be recovered or not;
/// - from Gymnasium's seeding rules, that randomness belongs to the rig and is seeded once, at
///   construction (a simulated rig takes a seed in its parameters; real hardware has none), so
///   the concept itself has no seed.
///
/// Two kinds of failure are kept apart (docs/guide.md, "Conventions", "Two tiers of checks"): a
/// trajectory that breaks the rig's limits is bad input and throws TrajectoryRejected (an
/// InvalidArgument) before anything moves; a fault during a run (a timeout, a tracking error, an
/// emergency stop) is an expected outcome and comes back as a RigStatus value.
#pragma once

#include <cassert>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/rig/stroke_record.hpp>

namespace wpg {

/// A trajectory or request a rig refuses before anything moves, because it breaks the rig's
/// limits (check_trajectory()). It is bad input to the rig, and an InvalidArgument; a Learner,
/// whose candidates may stray beyond the limits, catches this type alone and logs the trial as
/// rejected, so that any other error still reaches the caller.
class TrajectoryRejected : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// The heave limits a trajectory must respect, checked on its sampled setpoints.
struct RigLimits {
  /// Largest |z| a setpoint may command [m].
  double max_abs_z_m = 0.05;
  /// Largest |dz/dt| between consecutive setpoints, (z[i+1] - z[i]) f_s [m/s].
  double max_abs_velocity_m_s = 1.0;
  /// Largest |d^2z/dt^2| of the setpoints, (z[i+1] - 2 z[i] + z[i-1]) f_s^2 [m/s^2].
  double max_abs_acceleration_m_s2 = 40.0;
  /// Shortest and longest period a trajectory may have [s].
  double min_period_s = 0.2;
  double max_period_s = 10.0;
  /// Most periods (settling plus recorded) one run may last.
  int max_periods = 10000;

  friend bool operator==(const RigLimits&, const RigLimits&) = default;

  /// Throws InvalidArgument naming the first bad field.
  void validate() const {
    constexpr const char* kWho = "RigLimits";
    detail::require_positive(kWho, "max_abs_z_m", max_abs_z_m);
    detail::require_positive(kWho, "max_abs_velocity_m_s", max_abs_velocity_m_s);
    detail::require_positive(kWho, "max_abs_acceleration_m_s2", max_abs_acceleration_m_s2);
    detail::require_positive(kWho, "min_period_s", min_period_s);
    if (!(max_period_s >= min_period_s) || !std::isfinite(max_period_s))
      detail::fail(kWho, "max_period_s", ">= min_period_s = " + detail::to_text(min_period_s),
                   max_period_s);
    if (max_periods < 1)
      detail::fail(kWho, "max_periods", ">= 1", max_periods);
  }
};

/// What a rig is: read it before the first run, it does not change while the rig runs.
struct RigInfo {
  /// Fixed rate at which setpoints are played and signals sampled, f_s [Hz].
  double sample_rate_hz = 1000.0;
  /// Mass m of the plate, the m of the cost of transport (paper eq. (1)) [kg].
  double plate_mass_kg = 0.515;
  /// Metres travelled per radian of rotation, to turn the rotation angle x into a distance [m].
  double lever_radius_m = 0.36;
  /// Heave limits of the actuator.
  RigLimits limits{};

  friend bool operator==(const RigInfo&, const RigInfo&) = default;

  /// Throws InvalidArgument naming the first bad field.
  void validate() const {
    constexpr const char* kWho = "RigInfo";
    detail::require_positive(kWho, "sample_rate_hz", sample_rate_hz);
    detail::require_positive(kWho, "plate_mass_kg", plate_mass_kg);
    detail::require_positive(kWho, "lever_radius_m", lever_radius_m);
    limits.validate();
  }

  /// Number of setpoints in one period of `period_s`, or 0 if the period is not a whole number of
  /// samples (to 1e-9 relative) between 1 and 2^40.
  std::size_t samples_per_period(double period_s) const noexcept {
    const double n = period_s * sample_rate_hz;
    const double rounded = std::round(n);
    return rounded >= 1.0 && rounded <= 0x1p40 && std::abs(n - rounded) <= 1e-9 * rounded
               ? static_cast<std::size_t>(rounded)
               : 0;
  }
};

/// One run: play the one-period trajectory `settling_periods + periods` times back to back, and
/// record the last `periods` of them.
struct RunRequest {
  /// Period T of the trajectory [s]; the trajectory holds T f_s setpoints.
  double period_s = 1.0;
  /// Periods to record, k >= 1.
  int periods = 1;
  /// Periods to play first without recording, s >= 0 (let the fluid settle).
  int settling_periods = 0;
};

/// Why a run did not complete.
enum class RigFaultCode {
  timeout,         ///< the rig did not answer in time
  communication,   ///< the link to the rig failed or sent garbage
  tracking_error,  ///< the heave drifted too far from its command; the actuator was stopped
  overload,        ///< a force or current limit tripped
  emergency_stop,  ///< the emergency stop was pressed
  hardware,        ///< any other hardware failure
};

/// Name of a fault code, for logs.
constexpr const char* to_string(RigFaultCode code) noexcept {
  switch (code) {
    case RigFaultCode::timeout:
      return "timeout";
    case RigFaultCode::communication:
      return "communication";
    case RigFaultCode::tracking_error:
      return "tracking_error";
    case RigFaultCode::overload:
      return "overload";
    case RigFaultCode::emergency_stop:
      return "emergency_stop";
    case RigFaultCode::hardware:
      return "hardware";
  }
  return "unknown";
}

/// A fault: an expected outcome of running hardware, reported as a value. After any fault the
/// rig has stopped. If `recoverable`, the next run() may succeed (the trial is simply lost); if
/// not, every later run() reports the fault again until a person intervenes.
struct RigFault {
  RigFaultCode code = RigFaultCode::hardware;
  bool recoverable = false;
  /// Human-readable detail for the log.
  std::string detail;
};

/// The outcome of run() or stop(): success, or a RigFault.
class [[nodiscard]] RigStatus {
 public:
  /// Success.
  RigStatus() = default;
  /// Failure with `fault`.
  RigStatus(RigFault fault) : m_fault(std::move(fault)) {}  // NOLINT: implicit by design

  bool ok() const noexcept { return !m_fault.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  /// The fault. Requires !ok().
  const RigFault& fault() const noexcept {
    assert(m_fault.has_value() && "RigStatus::fault() of a successful status");
    return *m_fault;
  }

 private:
  std::optional<RigFault> m_fault;
};

/// A rig that plays periodic heave trajectories and measures the plate:
/// - `info()`: its sample rate, plate mass, lever radius and limits (RigInfo);
/// - `run(setpoints, request, record)`: checks the trajectory (throws TrajectoryRejected on bad
/// input
///   before anything moves, see check_trajectory()), plays it, fills the caller's StrokeRecord
///   (reusing its storage) with the recorded periods, and returns a RigStatus;
/// - `stop()`: brings the heave to rest at a safe position; safe to call at any time, also after
///   a fault.
template <class R>
concept RigInterface = requires(R& rig, const R& const_rig, std::span<const double> setpoints,
                                const RunRequest& request, StrokeRecord& record) {
  { const_rig.info() } -> std::convertible_to<const RigInfo&>;
  { rig.run(setpoints, request, record) } -> std::same_as<RigStatus>;
  { rig.stop() } -> std::same_as<RigStatus>;
};

/// The part of check_trajectory() that depends on the request alone: throws TrajectoryRejected
/// naming the problem if the period is outside the rig's range or not a whole number of
/// samples, or the period counts are out of range. Returns the samples per period. A Learner
/// calls it once at construction, so a run never starts with a request every trial would fail.
inline std::size_t check_request(const RigInfo& info, const RunRequest& request) {
  constexpr const char* kWho = "RigInterface::run";
  const RigLimits& lim = info.limits;
  if (!(request.period_s >= lim.min_period_s && request.period_s <= lim.max_period_s)) {
    detail::fail<TrajectoryRejected>(
        kWho, "request.period_s",
        "in [" + detail::to_text(lim.min_period_s) + ", " + detail::to_text(lim.max_period_s) + "]",
        request.period_s);
  }
  if (request.periods < 1)
    detail::fail<TrajectoryRejected>(kWho, "request.periods", ">= 1", request.periods);
  if (request.settling_periods < 0)
    detail::fail<TrajectoryRejected>(kWho, "request.settling_periods", ">= 0",
                                     request.settling_periods);
  if (request.periods > lim.max_periods - request.settling_periods)
    detail::fail<TrajectoryRejected>(
        kWho, "request.periods + request.settling_periods",
        "<= limits.max_periods = " + std::to_string(lim.max_periods),
        static_cast<long long>(request.periods) + request.settling_periods);
  const std::size_t n = info.samples_per_period(request.period_s);
  if (n == 0)
    detail::fail<TrajectoryRejected>(kWho, "request.period_s * sample_rate_hz",
                                     "a whole number of samples",
                                     request.period_s * info.sample_rate_hz);
  return n;
}

/// The check every RigInterface model applies before a run: throws TrajectoryRejected naming the
/// problem if the request is malformed (check_request()), if `setpoints` does not hold exactly
/// one period of samples, or if any setpoint is non-finite or breaks a limit (|z| up to
/// rounding, detail::within_limit(), so that a stroke scaled to a peak equal to the limit
/// passes). Velocities and accelerations are finite differences of the periodic sequence (the
/// last setpoint wraps to the first), and the first setpoint must be reachable within one sample
/// from `held_z_m`, where the rig holds the heave now.
inline void check_trajectory(const RigInfo& info, std::span<const double> setpoints,
                             const RunRequest& request, double held_z_m) {
  constexpr const char* kWho = "RigInterface::run";
  const RigLimits& lim = info.limits;
  const std::size_t n = check_request(info, request);
  if (setpoints.size() != n)
    detail::fail<TrajectoryRejected>(kWho, "setpoints length",
                                     "period_s * sample_rate_hz = " + std::to_string(n) +
                                         " (one period sampled at the rig's rate)",
                                     setpoints.size());
  const auto at = [&](std::size_t i) { return "setpoints[" + std::to_string(i) + "]"; };
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(setpoints[i]))
      detail::fail<TrajectoryRejected>(kWho, at(i), "finite", setpoints[i]);
    if (!detail::within_limit(std::abs(setpoints[i]), lim.max_abs_z_m)) {
      // Appended, not "|" + at(i): GCC 12 at -O3 takes that insert for an overlapping memcpy
      // (-Wrestrict, GCC PR 105329), an error with -Werror.
      std::string magnitude = "|";
      magnitude += at(i);
      magnitude += '|';
      detail::fail<TrajectoryRejected>(
          kWho, magnitude, "<= limits.max_abs_z_m = " + detail::to_text(lim.max_abs_z_m) + " m",
          setpoints[i]);
    }
  }
  const double fs = info.sample_rate_hz;
  const double start_velocity = (setpoints[0] - held_z_m) * fs;
  if (!(std::abs(start_velocity) <= lim.max_abs_velocity_m_s))
    detail::fail<TrajectoryRejected>(
        kWho, "(setpoints[0] - held z " + detail::to_text(held_z_m) + ") * f_s",
        "<= limits.max_abs_velocity_m_s = " + detail::to_text(lim.max_abs_velocity_m_s) +
            " m/s; start the trajectory where the rig holds the heave",
        start_velocity);
  for (std::size_t i = 0; i < n; ++i) {
    const double prev = setpoints[(i + n - 1) % n];
    const double next = setpoints[(i + 1) % n];
    const double velocity = (next - setpoints[i]) * fs;
    if (!(std::abs(velocity) <= lim.max_abs_velocity_m_s))
      detail::fail<TrajectoryRejected>(
          kWho, "velocity after " + at(i),
          "<= limits.max_abs_velocity_m_s = " + detail::to_text(lim.max_abs_velocity_m_s) + " m/s",
          velocity);
    const double acceleration = (next - 2.0 * setpoints[i] + prev) * fs * fs;
    if (!(std::abs(acceleration) <= lim.max_abs_acceleration_m_s2))
      detail::fail<TrajectoryRejected>(kWho, "acceleration at " + at(i),
                                       "<= limits.max_abs_acceleration_m_s2 = " +
                                           detail::to_text(lim.max_abs_acceleration_m_s2) +
                                           " m/s^2",
                                       acceleration);
  }
}

/// Samples one period of the waveform `z` (any callable double -> double, in metres) at the rig's
/// rate: setpoints[i] = z(i / f_s) for i < T f_s. Throws TrajectoryRejected if T f_s is not a whole
/// number of samples. Reuses the storage of `setpoints` when its size is unchanged.
template <class Waveform>
requires std::invocable<const Waveform&, double>
void sample_trajectory(const Waveform& z, double period_s, const RigInfo& info,
                       std::vector<double>& setpoints) {
  const std::size_t n = info.samples_per_period(period_s);
  if (n == 0)
    detail::fail<TrajectoryRejected>("sample_trajectory", "period_s * sample_rate_hz",
                                     "a whole number of samples", period_s * info.sample_rate_hz);
  setpoints.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    setpoints[i] = z(static_cast<double>(i) / info.sample_rate_hz);
}

}  // namespace wpg
