/// @file
/// @brief LearnerParams: the settings of a Learner's run, and the envelope it uses by default.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/policy/safety_envelope.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg {

/// The envelope a Learner uses unless told otherwise: |z| up to the rig's own limit, |z'| and
/// |z''| up to 80 % of the rig's, so that a stroke the envelope passes also passes the rig's
/// finite-difference checks of its sampled setpoints.
inline SafetyEnvelopeParams default_envelope(const RigLimits& limits) noexcept {
  return {.max_abs_z_m = limits.max_abs_z_m,
          .max_abs_velocity_m_s = 0.8 * limits.max_abs_velocity_m_s,
          .max_abs_acceleration_m_s2 = 0.8 * limits.max_abs_acceleration_m_s2};
}

/// The learner's seed when one user seed `seed` seeds both a simulated plate (MockPlate, with
/// `seed` itself) and the Learner, as `wpg-learn --seed` and learning_curves do: stream 1 of it,
/// stream_seed(seed, 1), so that the learner's perturbations never reuse the words the plate draws
/// for its noise (from the same seed they would draw the very same words).
constexpr std::uint64_t learner_seed(std::uint64_t seed) noexcept {
  return stream_seed(seed, 1);
}

/// Parameters of Learner. The two modes of the paper are presets of the same fields:
/// online learning (sec. 6.3, Fig. 6) is `periods_per_trial = 1, settling_periods = 0`;
/// episodic steady-state trials (sec. 5.5, Fig. 5) record several periods after settling ones.
struct LearnerParams {
  /// Total number of trials of the run, counted from the first trial (a resumed run stops where
  /// an uninterrupted one would).
  std::uint64_t trials = 400;
  /// Periods recorded per trial, k >= 1.
  int periods_per_trial = 1;
  /// Periods played before each trial's recorded ones, without recording (settling), s >= 0.
  int settling_periods = 0;
  /// A run stops after this many consecutive recoverable rig faults, as if the last one were
  /// not recoverable.
  int max_consecutive_faults = 5;
  /// Seed of the learner's generator, which draws the perturbations (the rig has its own). When
  /// one number seeds both the learner and a simulated plate, give the plate the number and the
  /// learner learner_seed() of it.
  std::uint64_t seed = 1;
  /// Every `eval_every` learning trials, one evaluation trial of the unperturbed policy w (the
  /// same periods per trial), logged as its own row (TrialLog), never counted as a learning trial
  /// and never told to the optimiser: it measures the policy, not the exploration around it. It
  /// does not feed the baseline either, so the optimiser sees the same kind of values with and
  /// without it (the rig's state and noise stream still advance through it). 0: none.
  std::uint64_t eval_every = 0;
  /// Limits on each candidate stroke's exact peaks; empty: default_envelope() of the rig's limits.
  std::optional<SafetyEnvelopeParams> envelope = std::nullopt;
  /// The trial log and the checkpoint are on disk before the next trial starts: every log row,
  /// checkpoint and the checkpoint's directory entry are synced (fsync), so that after a power
  /// loss the run resumes from its last trial. On for a rig; a simulation may turn it off (a
  /// kill then still loses nothing, a power loss may lose the last trials' files).
  /// docs/performance.md gives the cost per trial.
  bool durable = true;
  /// Free text describing the run's configuration. It is stored in the checkpoint, and resume
  /// refuses a checkpoint whose configuration differs.
  std::string config = {};

  void validate() const {
    constexpr const char* kWho = "LearnerParams";
    if (trials < 1)
      detail::fail(kWho, "trials", ">= 1", trials);
    if (periods_per_trial < 1)
      detail::fail(kWho, "periods_per_trial", ">= 1", periods_per_trial);
    if (settling_periods < 0)
      detail::fail(kWho, "settling_periods", ">= 0", settling_periods);
    if (max_consecutive_faults < 1)
      detail::fail(kWho, "max_consecutive_faults", ">= 1", max_consecutive_faults);
    if (envelope)
      envelope->validate();
    if (config.find('\n') != std::string::npos)
      detail::fail(kWho, "config", "a single line", "text with a newline");
  }
};

}  // namespace wpg
