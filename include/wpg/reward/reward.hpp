/// @file
/// @brief The Reward concept: what the Learner needs to score a trial from what a rig recorded.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>

#include <wpg/rig/rig_interface.hpp>
#include <wpg/rig/stroke_record.hpp>

namespace wpg {

/// How a record scored.
enum class RewardStatus {
  ok,              ///< `value` is the reward
  no_energy,       ///< the plate did not move: `value` is the reward of doing nothing (0 for the
                   ///< cost of transport), a valid if poor outcome
  invalid_record,  ///< the record cannot be scored (a NaN sample, too short); `detail` says why
};

/// The most diagnostics a reward may report per trial (the trial log's extra columns).
inline constexpr std::size_t kMaxRewardDiagnostics = 4;

/// A reward's verdict on one record. The Learner owns one and passes it to every score() call,
/// so `detail` keeps its storage and a running loop does not allocate.
struct RewardResult {
  RewardStatus status = RewardStatus::invalid_record;
  /// The reward (larger is better); meaningful unless status is invalid_record.
  double value = std::numeric_limits<double>::quiet_NaN();
  /// The reward's diagnostics, named by its diagnostic_names(), in that order; NaN where
  /// unknown. The trial log writes them after the status column.
  std::array<double, kMaxRewardDiagnostics> diagnostics = nan_diagnostics();
  /// Why the record was invalid; empty otherwise.
  std::string detail;

  /// Back to "nothing scored yet", keeping the storage of `detail`.
  void clear() noexcept {
    status = RewardStatus::invalid_record;
    value = std::numeric_limits<double>::quiet_NaN();
    diagnostics = nan_diagnostics();
    detail.clear();
  }

  static constexpr std::array<double, kMaxRewardDiagnostics> nan_diagnostics() noexcept {
    std::array<double, kMaxRewardDiagnostics> d{};
    d.fill(std::numeric_limits<double>::quiet_NaN());
    return d;
  }
};

/// A reward turns what a rig recorded into a value and a status, as a value, not an exception:
/// - `reward.score(record, result)`: fills `result` (cleared by the caller) for `record`; a record
///   it cannot score is `RewardStatus::invalid_record` with a `detail`, never a throw;
/// - `reward.diagnostic_names()`: the names of the diagnostics it reports (at most
///   kMaxRewardDiagnostics), which become columns of the trial log.
/// CostOfTransport (paper eq. (1)) is the first model.
template <class R>
concept Reward = requires(R& reward, const R& const_reward, const StrokeRecord& record,
                          RewardResult& result) {
  reward.score(record, result);
  { const_reward.diagnostic_names() } -> std::convertible_to<std::span<const std::string_view>>;
};

/// A Reward that can be built from a rig's description alone, `R::of_rig(info)` (the plate mass
/// and lever radius of the cost of transport): the Learner then builds it when none is given.
template <class R>
concept RewardOfRig = Reward<R> && requires(const RigInfo& info) {
  { R::of_rig(info) } -> std::same_as<R>;
};

}  // namespace wpg
