/// @file
/// @brief Learner: the trial loop of paper sec. 6 over any rig, policy, reward and ask/tell
/// optimiser, with a safety envelope, the trial log, an exact checkpoint after every trial,
/// resume and callbacks.
#pragma once

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/learning/checkpoint.hpp>
#include <wpg/learning/learner_params.hpp>
#include <wpg/learning/optimizer.hpp>
#include <wpg/learning/trial.hpp>
#include <wpg/learning/trial_log.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/policy/policy.hpp>
#include <wpg/policy/safety_envelope.hpp>
#include <wpg/policy/symmetric_stroke.hpp>
#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/reward/reward.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg {

namespace detail {

/// Stops `rig` when the scope is left by an exception (and only then), swallowing whatever the
/// stop itself throws: the exception in flight is the one to report.
template <RigInterface Rig>
struct StopOnThrow {
  Rig& rig;
  int exceptions = std::uncaught_exceptions();
  explicit StopOnThrow(Rig& r) : rig(r) {}
  StopOnThrow(const StopOnThrow&) = delete;
  StopOnThrow& operator=(const StopOnThrow&) = delete;
  ~StopOnThrow() {
    if (std::uncaught_exceptions() > exceptions) {
      try {
        (void)rig.stop();
      } catch (...) {  // NOLINT(bugprone-empty-catch): see above
      }
    }
  }
};

}  // namespace detail

/// The trial loop: ask the optimiser for a candidate, turn it into a waveform with the policy,
/// check its exact peaks against the safety envelope, sample it at the rig's rate and run it,
/// score the record with the reward, tell the optimiser, append a row to the TrialLog and
/// rewrite the Checkpoint. Once running, a trial allocates nothing on the learner's side.
///
/// Every expected outcome is a TrialResult value: a stroke outside the envelope or refused by
/// the rig (TrajectoryRejected) is `rejected`, a record the reward cannot score or a value the
/// optimiser cannot use is `invalid_measurement`, a RigFault is `rig_fault`. Anything else that
/// throws (a file that cannot be written, a bug) stops the rig and reaches the caller.
///
/// The defaults are the heaving plate's: the paper's stroke, the cost of transport of the rig's
/// own plate (CostOfTransport::of_rig(rig.info())), and shell weight perturbation.
template <RigInterface Rig, Policy P = SymmetricStroke, Reward R = CostOfTransport,
          AskTellOptimizer O = ShellWeightPerturbation<SymmetricStroke::kParameters>>
class Learner {
 public:
  using Parameters = typename P::Parameters;

  /// A learner whose reward is built from the rig's description, R::of_rig(rig.info()).
  Learner(Rig& rig, P policy, O optimizer, LearnerParams params) requires RewardOfRig<R>
      : Learner(rig, std::move(policy), std::move(optimizer), std::move(params),
                R::of_rig(rig.info())) {}

  /// Throws InvalidArgument for invalid parameters, an optimiser whose dimension is not the
  /// policy's, an initial stroke whose peak |z| is beyond the rig's limit, or a trial the rig
  /// cannot run whatever the stroke (check_request(): the initial stroke's period outside the
  /// rig's range or not a whole number of samples, too many periods).
  Learner(Rig& rig, P policy, O optimizer, LearnerParams params, R reward)
      : m_rig(rig),
        m_policy(std::move(policy)),
        m_reward(std::move(reward)),
        m_optimizer(std::move(optimizer)),
        m_params(validated(std::move(params))),
        m_envelope(m_params.envelope.value_or(default_envelope(m_rig.info().limits))),
        m_rng(m_params.seed),
        m_log(m_policy.dimension(), m_reward.diagnostic_names(), m_params.durable,
              {.timing = learns_timing}) {
    constexpr const char* kWho = "Learner";
    if (m_optimizer.parameters().size() != m_policy.dimension()) {
      detail::fail(kWho, "optimizer dimension",
                   "the policy's dimension " + std::to_string(m_policy.dimension()),
                   m_optimizer.parameters().size());
    }
    if (m_reward.diagnostic_names().size() > kMaxRewardDiagnostics) {
      detail::fail(kWho, "reward diagnostics", "<= " + std::to_string(kMaxRewardDiagnostics),
                   m_reward.diagnostic_names().size());
    }
    const RigInfo& info = m_rig.info();
    const auto initial = m_policy.waveform(m_optimizer.parameters());
    if (!detail::within_limit(initial.amplitude(), info.limits.max_abs_z_m)) {
      detail::fail(kWho, "the initial stroke's peak |z|",
                   "<= the rig's max_abs_z_m = " + detail::to_text(info.limits.max_abs_z_m),
                   initial.amplitude());
    }
    m_request = {.period_s = initial.period(),
                 .periods = m_params.periods_per_trial,
                 .settling_periods = m_params.settling_periods};
    check_request(info, m_request);
  }

  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  /// Writes the trial log to `path`: a new file with a header, or, after resume(), the existing
  /// one cut back to the checkpoint's trials. When run() opens it, it refuses to replace an
  /// existing file unless `overwrite` (TrialLog::create()). Throws InvalidArgument if it is the
  /// checkpoint's path or its temporary file's (detail::require_distinct()).
  void set_log(std::filesystem::path path, bool overwrite = false) {
    if (m_checkpoint)
      require_distinct_files(path, m_checkpoint->path());
    m_log_path = std::move(path);
    m_overwrite_log = overwrite;
  }

  /// Writes a checkpoint to `path` after every trial, durably unless `params.durable` is false
  /// (Checkpoint). Takes the checkpoint's lock at once if the file exists, otherwise at the first
  /// save. Throws InvalidArgument if it is the log's path or its temporary file's, IoError if it
  /// is not a regular file or another run holds its lock.
  void set_checkpoint(std::filesystem::path path) {
    if (!m_log_path.empty())
      require_distinct_files(m_log_path, path);
    m_checkpoint.reset();  // its lock first: `path` may be the same file
    m_checkpoint = std::make_unique<Checkpoint>(std::move(path), m_params.durable);
  }

  /// Adds the column `true_reward` to the trial log: `truth(w)`, the true (noise-free) reward of
  /// the policy w after each row, which only a simulator knows (for MockPlate:
  /// steady_state_truth() on its noise_free() parameters). Throws LogicError once run() has
  /// opened the log.
  void set_truth(std::function<double(const Parameters&)> truth) {
    if (m_log.is_open())
      throw LogicError("Learner::set_truth: the log is open; call it before run()");
    m_truth = std::move(truth);
    m_log = TrialLog(m_policy.dimension(), m_reward.diagnostic_names(), m_params.durable,
                     {.timing = learns_timing, .true_reward = static_cast<bool>(m_truth)});
  }

  /// Restores the state from the checkpoint file set by set_checkpoint(). Throws FormatError if
  /// it is torn, corrupt or was written with a different configuration, IoError if unreadable,
  /// LogicError without set_checkpoint(). run() then refuses (FormatError) a log whose header
  /// and first rows are not the ones the checkpoint covers (TrialLog::resume()).
  void resume() {
    if (!m_checkpoint)
      throw LogicError("Learner::resume: no checkpoint; call set_checkpoint() first");
    m_checkpoint->load([this](std::istream& is, const std::string& where) { restore(is, where); });
    m_resumed = true;
  }

  /// Runs trials until `params.trials` are done, a callback returns false, or the rig fails,
  /// then brings the rig to rest with stop(). The checkpoint is written before the stop, so a
  /// resumed run continues from the state the last trial left.
  ///
  /// If anything throws on the way out of run() (a file that cannot be written, a rig's
  /// exception), the rig is stopped before the exception propagates.
  RunSummary run(const TrialCallback& callback = {}) {
    const detail::StopOnThrow<Rig> guard{m_rig};
    open_log();
    RunSummary summary;
    while (m_trial < m_params.trials) {
      const bool fault_stops_run = step();
      const TrialResult& result = m_result;
      switch (result.status) {
        case TrialStatus::ok:
          ++summary.ok;
          break;
        case TrialStatus::rejected:
          ++summary.rejected;
          break;
        case TrialStatus::invalid_measurement:
          ++summary.invalid;
          break;
        case TrialStatus::rig_fault:
          ++summary.faults;
          break;
      }
      summary.trials = m_trial;
      if (fault_stops_run) {
        summary.reason = StopReason::rig_fault;
        summary.fault = result.fault;
        break;
      }
      if (callback && !callback(result)) {
        summary.reason = StopReason::callback;
        break;
      }
    }
    summary.trials = m_trial;
    (void)m_rig.stop();
    return summary;
  }

  /// Trials done so far.
  std::uint64_t trials_done() const noexcept { return m_trial; }
  const O& optimizer() const noexcept { return m_optimizer; }
  const P& policy() const noexcept { return m_policy; }
  const R& reward() const noexcept { return m_reward; }
  const SafetyEnvelope& envelope() const noexcept { return m_envelope; }
  const TrialResult& last_result() const noexcept { return m_result; }
  /// The last evaluation trial (LearnerParams::eval_every); its `trial` is 0 before the first.
  const TrialResult& last_evaluation() const noexcept { return m_evaluation; }
  const LearnerParams& params() const noexcept { return m_params; }
  /// The header row of this learner's trial log (TrialLog::header()).
  const std::string& log_header() const noexcept { return m_log.header(); }

 private:
  /// Whether the policy learns its period and amplitude (TimedStroke::kLearnsTiming): the log
  /// then holds the values each trial played.
  static constexpr bool learns_timing = [] {
    if constexpr (requires { P::kLearnsTiming; })
      return P::kLearnsTiming;
    else
      return false;
  }();

  static LearnerParams validated(LearnerParams params) {
    params.validate();
    return params;
  }

  static void require_distinct_files(const std::filesystem::path& log,
                                     const std::filesystem::path& checkpoint) {
    const detail::OutputName outputs[] = {
        {"trial log", log},
        {"the trial log's temporary file", detail::temporary_path(log)},
        {"checkpoint", checkpoint},
        {"the checkpoint's temporary file", detail::temporary_path(checkpoint)}};
    detail::require_distinct(outputs);
  }

  /// One trial: the whole pipeline, logged and checkpointed. True if its rig fault ends the run.
  bool step() {
    TrialResult& r = m_result;
    r.trial = m_trial + 1;
    r.reward = r.baseline = std::numeric_limits<double>::quiet_NaN();
    r.diagnostics = RewardResult::nan_diagnostics();
    r.detail.clear();
    r.fault.reset();
    const auto& candidate = m_optimizer.ask(m_rng);
    r.z = candidate - m_optimizer.parameters();
    const auto waveform = m_policy.waveform(candidate);
    r.period_s = waveform.period();
    r.amplitude_m = waveform.amplitude();
    if (const auto violation = m_envelope.check(waveform)) {
      reject(r, violation->message());
    } else if (play(waveform, r)) {
      measure_and_tell(r);
    }
    r.w = m_optimizer.parameters();
    ++m_trial;
    bool stops = update_fault_streak(r);
    if (m_truth)
      r.true_reward = m_truth(m_optimizer.parameters());
    if (m_log.is_open())
      m_log.append(r);
    if (m_params.eval_every > 0 && m_trial % m_params.eval_every == 0)
      stops = evaluate(stops) || stops;
    if (m_checkpoint)
      m_checkpoint->save([this](std::ostream& os) { save(os); });
    return stops;
  }

  /// The evaluation trial after learning trial m_trial: plays w itself, logs it, tells nothing.
  /// It is part of that trial's checkpoint, so every eval_every-th trial has exactly one row of
  /// it; when that trial's fault already ends the run (`stopping`), the row says so and nothing
  /// is played. True if its own rig fault ends the run.
  bool evaluate(bool stopping) {
    TrialResult& e = m_evaluation;
    e.trial = m_trial;
    e.evaluation = true;
    e.reward = e.baseline = std::numeric_limits<double>::quiet_NaN();
    e.diagnostics = RewardResult::nan_diagnostics();
    e.detail.clear();
    e.fault.reset();
    e.w = m_optimizer.parameters();
    e.z.setZero(e.w.size());
    e.status = TrialStatus::ok;
    const auto waveform = m_policy.waveform(m_optimizer.parameters());
    if (stopping) {
      e.status = TrialStatus::rig_fault;
      e.detail = "not played: the learning trial's fault ends the run";
    } else if (const auto violation = m_envelope.check(waveform)) {
      e.status = TrialStatus::rejected;
      e.detail = violation->message();
    } else if (play(waveform, e, false)) {
      m_score.clear();
      m_reward.score(m_record, m_score);
      e.diagnostics = m_score.diagnostics;
      if (m_score.status == RewardStatus::invalid_record || !std::isfinite(m_score.value)) {
        e.status = TrialStatus::invalid_measurement;
        e.detail = m_score.status == RewardStatus::invalid_record ? m_score.detail
                                                                  : "reward is not finite";
      } else {
        e.reward = m_score.value;
      }
    }
    e.true_reward =
        m_truth ? m_truth(m_optimizer.parameters()) : std::numeric_limits<double>::quiet_NaN();
    const bool stops = !stopping && update_fault_streak(e);
    if (m_log.is_open())
      m_log.append(e);
    return stops;
  }

  /// The trial did not happen or did not count: its status and why, and the candidate dropped.
  void reject(TrialResult& r, std::string_view why, TrialStatus status = TrialStatus::rejected) {
    r.status = status;
    r.detail = why;
    m_optimizer.discard();
  }

  /// Counts the trial into the streak of recoverable rig faults and says whether its fault ends
  /// the run: a non-recoverable one, or the max_consecutive_faults-th in a row. A fault that ends
  /// the run resets the streak, in the trial's own checkpoint: the resume that follows comes
  /// after a person acted.
  bool update_fault_streak(const TrialResult& r) {
    if (r.status != TrialStatus::rig_fault) {
      m_consecutive_faults = 0;
      return false;
    }
    assert(r.fault.has_value() && "a rig_fault trial carries its fault");
    ++m_consecutive_faults;
    const bool stops =
        !r.fault->recoverable || m_consecutive_faults >= m_params.max_consecutive_faults;
    if (stops)
      m_consecutive_faults = 0;
    return stops;
  }

  /// Samples the waveform at the rig's rate and plays it. False, with `r` filled in and (if
  /// `candidate`) the candidate discarded, when the rig refused it (its own limits, checked
  /// before anything moves: `rejected`) or faulted.
  template <class Waveform>
  bool play(const Waveform& waveform, TrialResult& r, bool candidate = true) {
    const auto fail = [&](std::string_view why, TrialStatus status) {
      if (candidate) {
        reject(r, why, status);
      } else {
        r.status = status;
        r.detail = why;
      }
    };
    m_request.period_s = waveform.period();
    try {
      sample_trajectory(waveform, m_request.period_s, m_rig.info(), m_setpoints);
      if (const RigStatus status = m_rig.run(m_setpoints, m_request, m_record); !status.ok())
        r.fault = status.fault();
    } catch (const TrajectoryRejected& e) {
      fail(e.what(), TrialStatus::rejected);
      return false;
    }
    if (r.fault) {
      fail(std::string(to_string(r.fault->code)) + ": " + r.fault->detail, TrialStatus::rig_fault);
      return false;
    }
    return true;
  }

  void measure_and_tell(TrialResult& r) {
    RewardResult& score = m_score;
    score.clear();
    m_reward.score(m_record, score);
    r.diagnostics = score.diagnostics;
    if (score.status == RewardStatus::invalid_record) {
      reject(r, score.detail, TrialStatus::invalid_measurement);
      return;
    }
    r.reward = score.value;
    if (!std::isfinite(r.reward)) {
      reject(r, "reward is not finite", TrialStatus::invalid_measurement);
      return;
    }
    if (!m_optimizer.try_tell(r.reward)) {  // finite, but too large to update with
      reject(r,
             "reward " + detail::to_text(r.reward) +
                 " gives an update that is not finite; scale the reward or the learning rate "
                 "down",
             TrialStatus::invalid_measurement);
      return;
    }
    r.status = TrialStatus::ok;
    r.baseline = m_optimizer.last_baseline();
  }

  void open_log() {
    if (m_log_path.empty() || m_log.is_open())
      return;
    if (m_resumed) {
      if (!m_resumed_log_digest) {
        throw FormatError("checkpoint '" + m_checkpoint->path().string() +
                          "' was written by a run without a trial log, so it cannot resume the "
                          "log '" +
                          m_log_path.string() + "'; resume without a log, or start a new run");
      }
      const std::uint64_t evaluations = m_params.eval_every > 0 ? m_trial / m_params.eval_every : 0;
      m_log.resume(m_log_path, m_trial + evaluations, *m_resumed_log_digest);
    } else
      m_log.create(m_log_path, m_overwrite_log);
  }

  // The state as text is public, for stores other than the checkpoint file.
 public:
  /// Writes the learner's whole state as exact text: its configuration line, the trials done,
  /// the fault streak, the generator, the optimiser's state and, for a CheckpointableRig, the
  /// rig's. This is the checkpoint's body; resume() reads it back from there.
  void save(std::ostream& os) const {
    os << "config " << m_params.config << '\n';
    detail::write_count(os, "trial", m_trial);
    detail::write_count(os, "consecutive_faults", static_cast<std::uint64_t>(m_consecutive_faults));
    const auto log_digest = detail::Fnv1a64::hex(m_log.digest());
    os << "log "
       << (m_log.is_open() ? std::string_view(log_digest.data(), log_digest.size()) : "none")
       << '\n';
    os << "rng " << m_rng << '\n';
    m_optimizer.save(os);
    if constexpr (CheckpointableRig<Rig>) {
      os << "rig 1\n";
      m_rig.save(os);
    } else {
      os << "rig 0\n";
    }
  }

  /// Restores a state written by save() of a learner with the same configuration. Throws
  /// FormatError, naming `where`, for corrupt text or a state of another configuration; the
  /// learner and its rig are then unchanged.
  void restore(std::istream& is, const std::string& where = "learner state") {
    detail::expect_key(is, "config");
    std::string config;
    is.get();  // the space after the key
    std::getline(is, config);
    if (config != m_params.config) {
      throw FormatError(where + " was written by a run configured as '" + config + "', not '" +
                        m_params.config +
                        "'; resume with the same settings or start a new checkpoint");
    }
    const std::uint64_t trial = detail::read_count_field(is, "trial");
    const std::uint64_t faults = detail::read_count_field(is, "consecutive_faults");
    if (faults >= static_cast<std::uint64_t>(m_params.max_consecutive_faults) || faults > trial)
      throw FormatError(where + " holds an impossible fault streak of " + std::to_string(faults));
    detail::expect_key(is, "log");
    const std::string log = detail::read_token(is, "log");
    std::optional<std::uint64_t> log_digest;
    if (log != "none") {
      std::uint64_t digest = 0;
      const auto [end, error] = std::from_chars(log.data(), log.data() + log.size(), digest, 16);
      if (log.size() != 16 || error != std::errc{} || end != log.data() + log.size())
        throw FormatError(where + " holds a corrupt log digest '" + log + "'");
      log_digest = digest;
    }
    detail::expect_key(is, "rng");
    Rng rng;
    if (!(is >> rng))
      throw FormatError(where + " holds a corrupt generator state");
    O optimizer = m_optimizer;
    optimizer.load(is);
    const std::uint64_t has_rig = detail::read_count_field(is, "rig");
    if constexpr (CheckpointableRig<Rig>) {
      if (has_rig != 1)
        throw FormatError(where + " holds no rig state for this rig");
      m_rig.load(is);
    } else {
      if (has_rig != 0)
        throw FormatError(where + " holds the state of a different rig");
    }
    m_trial = trial;
    m_resumed_log_digest = log_digest;
    m_consecutive_faults = static_cast<int>(faults);
    m_rng = rng;
    m_optimizer = std::move(optimizer);
  }

 private:
  Rig& m_rig;
  P m_policy;
  R m_reward;
  O m_optimizer;
  LearnerParams m_params;
  SafetyEnvelope m_envelope;
  Rng m_rng;
  RunRequest m_request{};
  std::uint64_t m_trial = 0;
  /// Recoverable rig faults in a row up to the last trial, always below max_consecutive_faults
  /// (update_fault_streak()); checkpointed, so that a resumed run stops where an uninterrupted
  /// one would.
  int m_consecutive_faults = 0;
  bool m_resumed = false;
  /// The checkpoint's digest of the log it covers (TrialLog::digest()); empty: it had no log.
  std::optional<std::uint64_t> m_resumed_log_digest;
  std::vector<double> m_setpoints;
  StrokeRecord m_record;
  RewardResult m_score;
  TrialResult m_result;
  TrialResult m_evaluation;
  std::function<double(const Parameters&)> m_truth;  // set_truth(); empty: no true_reward column
  TrialLog m_log;
  std::filesystem::path m_log_path;
  bool m_overwrite_log = false;
  std::unique_ptr<Checkpoint> m_checkpoint;  // (an optional trips GCC 12's maybe-uninitialized)
};

/// A learner of the rig's own cost of transport, CostOfTransport::of_rig(rig.info()).
template <RigInterface Rig, Policy P, AskTellOptimizer O>
Learner(Rig&, P, O, LearnerParams) -> Learner<Rig, P, CostOfTransport, O>;

template <RigInterface Rig, Policy P, AskTellOptimizer O, Reward R>
Learner(Rig&, P, O, LearnerParams, R) -> Learner<Rig, P, R, O>;

}  // namespace wpg
