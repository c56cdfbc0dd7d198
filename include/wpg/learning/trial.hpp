/// @file
/// @brief What one trial of the Learner did (TrialResult) and why a run ended (RunSummary).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>

#include <wpg/reward/reward.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg {

/// How one trial ended. Every outcome is a value. A run ends early only on a non-recoverable rig
/// fault, on `max_consecutive_faults` recoverable ones in a row, or when a callback says so
/// (StopReason).
enum class TrialStatus {
  ok,                   ///< measured and applied
  rejected,             ///< the stroke broke the safety envelope or the rig's limits; it never
                        ///< moved the rig
  invalid_measurement,  ///< the record was malformed (e.g. a NaN sample), or the reward not
                        ///< finite or not usable by the optimiser
  rig_fault,            ///< the rig reported a fault during the run
};

constexpr const char* to_string(TrialStatus status) noexcept {
  switch (status) {
    case TrialStatus::ok:
      return "ok";
    case TrialStatus::rejected:
      return "rejected";
    case TrialStatus::invalid_measurement:
      return "invalid_measurement";
    case TrialStatus::rig_fault:
      return "rig_fault";
  }
  return "unknown";
}

/// What one trial did, as passed to callbacks and written to the log. The Learner reuses one
/// TrialResult, so its vectors and strings keep their storage from trial to trial.
struct TrialResult {
  /// 1-based trial number.
  std::uint64_t trial = 0;
  TrialStatus status = TrialStatus::ok;
  /// The measured reward of the candidate w + z (NaN if the record was not scored: a rejected or
  /// faulted trial, or an invalid record).
  double reward = std::numeric_limits<double>::quiet_NaN();
  /// The baseline b used by the update (NaN unless status is ok).
  double baseline = std::numeric_limits<double>::quiet_NaN();
  /// The reward's diagnostics, named by its diagnostic_names() (for CostOfTransport: energy_j
  /// and distance_m); NaN unless the record was scored.
  std::array<double, kMaxRewardDiagnostics> diagnostics = RewardResult::nan_diagnostics();
  /// The policy after this trial's update, and this trial's perturbation z.
  Eigen::VectorXd w;
  Eigen::VectorXd z;
  /// The period [s] and the peak |z| [m] of the candidate's stroke: what the trial played, or
  /// would have played if rejected. Logged for a policy that learns them (TimedStroke).
  double period_s = std::numeric_limits<double>::quiet_NaN();
  double amplitude_m = std::numeric_limits<double>::quiet_NaN();
  /// Why the trial was rejected, invalid or faulted; empty when ok.
  std::string detail = {};
  /// Set for rig_fault.
  std::optional<RigFault> fault = std::nullopt;
  /// An evaluation trial (LearnerParams::eval_every): the unperturbed policy w was played, z is
  /// zero, and nothing was told to the optimiser. `trial` is the learning trial it follows.
  bool evaluation = false;
  /// The true reward of the policy w after this trial, from Learner::set_truth() (a simulator's
  /// noise-free value); NaN without one.
  double true_reward = std::numeric_limits<double>::quiet_NaN();
};

/// Why Learner::run() returned.
enum class StopReason {
  completed,  ///< all `trials` trials are done
  callback,   ///< a callback asked to stop
  rig_fault,  ///< a non-recoverable fault, or too many recoverable ones in a row
};

struct RunSummary {
  StopReason reason = StopReason::completed;
  /// Trials done in total (including those before a resume).
  std::uint64_t trials = 0;
  /// Trials of each outcome during this call.
  std::uint64_t ok = 0, rejected = 0, invalid = 0, faults = 0;
  /// The fault that ended the run, for StopReason::rig_fault.
  std::optional<RigFault> fault = std::nullopt;
};

/// Observes each trial after it has been logged and checkpointed; return false to stop the run.
using TrialCallback = std::function<bool(const TrialResult&)>;

}  // namespace wpg
