/// @file
/// @brief Learner: the trial loop of paper sec. 6 over any RigInterface, with a CSV trial log,
/// an exact checkpoint after every trial, resume, callbacks and a safety envelope.
#pragma once

#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/detail/file_io.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/policy/safety_envelope.hpp>
#include <wpg/policy/symmetric_stroke.hpp>
#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg {

/// How one trial ended. Every outcome is a value. A run ends early only on a non-recoverable rig
/// fault, on `max_consecutive_faults` recoverable ones in a row, or when a callback says so
/// (StopReason).
enum class TrialStatus {
  ok,                   ///< measured and applied
  rejected,             ///< the stroke broke the safety envelope or the rig's limits; it never
                        ///< moved the rig
  invalid_measurement,  ///< the record was malformed (e.g. a NaN sample) or the reward not finite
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
    if (max_consecutive_faults < 1) {
      detail::fail(kWho, "max_consecutive_faults", ">= 1", max_consecutive_faults);
    }
    if (config.find('\n') != std::string::npos) {
      detail::fail(kWho, "config", "a single line", "text with a newline");
    }
  }
};

/// What one trial did, as passed to callbacks and written to the log.
struct TrialResult {
  /// 1-based trial number.
  std::uint64_t trial = 0;
  TrialStatus status = TrialStatus::ok;
  /// The measured reward 1 / c_mt (NaN unless status is ok).
  double reward = std::numeric_limits<double>::quiet_NaN();
  /// The baseline b used by the update (NaN unless status is ok).
  double baseline = std::numeric_limits<double>::quiet_NaN();
  /// Energy and distance of the recorded periods (NaN unless measured).
  double energy_j = std::numeric_limits<double>::quiet_NaN();
  double distance_m = std::numeric_limits<double>::quiet_NaN();
  /// The policy after this trial's update, and this trial's perturbation z.
  SymmetricStroke::Parameters w = SymmetricStroke::Parameters::Zero();
  SymmetricStroke::Parameters z = SymmetricStroke::Parameters::Zero();
  /// Why the trial was rejected, invalid or faulted; empty when ok.
  std::string detail = {};
  /// Set for rig_fault.
  std::optional<RigFault> fault = std::nullopt;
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

/// A rig whose complete state can be written and restored (MockPlate): its state then goes into
/// the checkpoint, so a resumed simulated run repeats an uninterrupted one bit for bit. A real rig
/// has physical state that cannot be restored, and does not model this.
template <class R>
concept CheckpointableRig = requires(const R& rig, R& mutable_rig, std::ostream& os,
                                     std::istream& is) {
  rig.save(os);
  mutable_rig.load(is);
};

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

/// The trial loop: ask the optimiser for a candidate stroke, check it against the safety envelope,
/// run it on the rig, turn the record into a reward, tell the optimiser, append a row to the trial
/// log and rewrite the checkpoint. Once running, a trial allocates nothing on the learner's side.
///
/// Files: `log_path` gets a CSV header and one flushed row per trial with the columns
/// `trial,reward,baseline,w1..w5,z1..z5,status,energy_j,distance_m,detail`; `checkpoint_path`
/// holds the whole state (trial count, fault streak, generator, optimiser, and the rig's state
/// for a CheckpointableRig) as exact plain text, replaced atomically after every trial.
template <RigInterface Rig, class Optimizer = ShellWeightPerturbation<5>>
class Learner {
 public:
  using Parameters = SymmetricStroke::Parameters;

  /// Throws InvalidArgument for invalid parameters, a stroke amplitude beyond the rig's limits, or
  /// a trial the rig cannot run whatever the stroke (check_request(): the period outside the
  /// rig's range or not a whole number of samples, too many periods).
  Learner(Rig& rig, SymmetricStroke stroke, Optimizer optimizer, LearnerParams params,
          CostOfTransportParams reward = {}, SafetyEnvelopeParams envelope = {},
          std::uint64_t seed = 1)
      : m_rig(rig),
        m_stroke(stroke),
        m_optimizer(std::move(optimizer)),
        m_params(std::move(params)),
        m_reward(reward),
        m_envelope(envelope),
        m_rng(seed) {
    m_params.validate();
    if (m_optimizer.parameters().size() != SymmetricStroke::kParameters) {
      detail::fail("Learner", "optimizer dimension", "5 (the stroke's parameters)",
                   m_optimizer.parameters().size());
    }
    const RigInfo& info = m_rig.info();
    if (m_stroke.params().amplitude_m > info.limits.max_abs_z_m) {
      detail::fail("Learner", "stroke amplitude_m",
                   "<= the rig's max_abs_z_m = " + detail::to_text(info.limits.max_abs_z_m),
                   m_stroke.params().amplitude_m);
    }
    m_request = {.period_s = m_stroke.params().period_s,
                 .periods = m_params.periods_per_trial,
                 .settling_periods = m_params.settling_periods};
    check_request(info, m_request);
  }

  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;
  ~Learner() {
    if (m_log_fd >= 0)
      ::close(m_log_fd);
  }

  /// Writes the trial log to `path`: a new file with a header, or, after resume(), the existing
  /// one cut back to the checkpoint's trials. When run() opens it, it refuses to replace an
  /// existing file unless `overwrite` and throws IoError on failure.
  void set_log(std::filesystem::path path, bool overwrite = false) {
    m_log_path = std::move(path);
    m_overwrite_log = overwrite;
  }

  /// Writes a checkpoint to `path` after every trial.
  void set_checkpoint(std::filesystem::path path) {
    m_checkpoint_path = std::move(path);
    m_checkpoint_tmp = m_checkpoint_path;
    m_checkpoint_tmp += ".tmp";
  }

  /// Restores the state from the checkpoint file set by set_checkpoint(). Throws FormatError if
  /// it is corrupt or was written with a different configuration, IoError if unreadable.
  void resume() {
    std::ifstream file(m_checkpoint_path);
    if (!file) {
      throw IoError("cannot read checkpoint '" + m_checkpoint_path.string() +
                    "'; start without --resume to begin a new run");
    }
    std::stringstream text;
    text << file.rdbuf();
    restore(text);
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
        (void)m_rig.stop();
        return summary;
      }
      if (callback && !callback(result)) {
        summary.reason = StopReason::callback;
        (void)m_rig.stop();
        return summary;
      }
    }
    summary.trials = m_trial;
    (void)m_rig.stop();
    return summary;
  }

  /// Trials done so far.
  std::uint64_t trials_done() const noexcept { return m_trial; }
  const Optimizer& optimizer() const noexcept { return m_optimizer; }
  const SymmetricStroke& stroke() const noexcept { return m_stroke; }
  const TrialResult& last_result() const noexcept { return m_result; }
  const LearnerParams& params() const noexcept { return m_params; }

  /// The header row of the trial log.
  static std::string log_header() {
    return "trial,reward,baseline,w1,w2,w3,w4,w5,z1,z2,z3,z4,z5,status,energy_j,distance_m,detail";
  }

 private:
  /// One trial: the whole pipeline, logged and checkpointed. True if its rig fault ends the run.
  bool step() {
    TrialResult& r = m_result;
    r.trial = m_trial + 1;
    r.reward = r.baseline = r.energy_j = r.distance_m = std::numeric_limits<double>::quiet_NaN();
    r.detail.clear();
    r.fault.reset();
    const Parameters& candidate = m_optimizer.ask(m_rng);
    const StrokeWaveform waveform = m_stroke.waveform(candidate);
    r.z = candidate - m_optimizer.parameters();
    if (const auto violation = m_envelope.check(waveform)) {
      r.status = TrialStatus::rejected;
      r.detail = violation->message();
      m_optimizer.discard();
    } else {
      sample_trajectory(waveform, m_request.period_s, m_rig.info(), m_setpoints);
      if (play(r))
        measure_and_tell(r);
    }
    r.w = m_optimizer.parameters();
    ++m_trial;
    const bool stops = update_fault_streak(r);
    append_log_row(r);
    write_checkpoint();
    return stops;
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
    ++m_consecutive_faults;
    const bool stops =
        !r.fault->recoverable || m_consecutive_faults >= m_params.max_consecutive_faults;
    if (stops)
      m_consecutive_faults = 0;
    return stops;
  }

  /// Plays the sampled stroke. False, with `r` filled in and the candidate discarded, when the
  /// rig refused it (its own limits, checked before anything moves: `rejected`) or faulted.
  bool play(TrialResult& r) {
    RigStatus status;
    try {
      status = m_rig.run(m_setpoints, m_request, m_record);
    } catch (const InvalidArgument& e) {
      r.status = TrialStatus::rejected;
      r.detail = e.what();
      m_optimizer.discard();
      return false;
    }
    if (!status.ok()) {
      r.status = TrialStatus::rig_fault;
      r.fault = status.fault();
      r.detail = std::string(to_string(status.fault().code)) + ": " + status.fault().detail;
      m_optimizer.discard();
      return false;
    }
    return true;
  }

  void measure_and_tell(TrialResult& r) {
    try {
      const CostOfTransportBreakdown& b = m_reward.evaluate(m_record);
      r.energy_j = b.energy_j;
      r.distance_m = b.distance_m;
      r.reward = b.reward();
    } catch (const InvalidArgument& e) {  // a broken sensor: an outcome, not an error
      r.status = TrialStatus::invalid_measurement;
      r.detail = e.what();
      m_optimizer.discard();
      return;
    }
    if (!std::isfinite(r.reward)) {
      r.status = TrialStatus::invalid_measurement;
      r.detail = "reward is not finite";
      m_optimizer.discard();
      return;
    }
    try {
      m_optimizer.tell(r.reward);
    } catch (const InvalidArgument& e) {  // finite, but too large to update with
      r.status = TrialStatus::invalid_measurement;
      r.detail = e.what();
      m_optimizer.discard();
      return;
    }
    r.status = TrialStatus::ok;
    r.baseline = m_optimizer.last_baseline();
  }

  void open_log() {
    if (m_log_path.empty() || m_log_fd >= 0)
      return;
    const std::string header = log_header() + "\n";
    if (m_resumed) {
      truncate_log_to_checkpoint(header);
    } else {
      if (!m_overwrite_log && std::filesystem::exists(m_log_path)) {
        throw IoError("trial log '" + m_log_path.string() +
                      "' exists; pass --resume to continue that run, or choose another --log");
      }
      std::filesystem::path tmp = m_log_path;
      tmp += ".tmp";
      detail::write_file_atomically(m_log_path, tmp, header);
    }
    m_log_fd = ::open(m_log_path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (m_log_fd < 0)
      detail::fail_io("cannot open trial log", m_log_path);
  }

  /// Keeps the header and the first trials_done() rows of the existing log: a run killed after
  /// its log row but before its checkpoint leaves one row too many, and a torn last line.
  void truncate_log_to_checkpoint(const std::string& header) {
    std::ifstream in(m_log_path);
    if (!in) {
      throw IoError("cannot read trial log '" + m_log_path.string() +
                    "' to resume; it must be the log of the checkpointed run");
    }
    std::string line, kept;
    if (!std::getline(in, line) || line + "\n" != header) {
      throw FormatError("trial log '" + m_log_path.string() +
                        "' does not start with the expected header; it is not a wpg trial log");
    }
    kept = header;
    std::uint64_t rows = 0;
    while (rows < m_trial && std::getline(in, line) && !in.eof()) {
      kept += line + "\n";
      ++rows;
    }
    if (rows < m_trial) {
      throw FormatError("trial log '" + m_log_path.string() + "' holds " + std::to_string(rows) +
                        " complete rows but the checkpoint is at trial " + std::to_string(m_trial) +
                        "; they belong to different runs");
    }
    std::filesystem::path tmp = m_log_path;
    tmp += ".tmp";
    detail::write_file_atomically(m_log_path, tmp, kept);
  }

  void append_log_row(const TrialResult& r) {
    if (m_log_fd < 0)
      return;
    auto& os = m_text;
    os.clear_text();
    os << r.trial << ',';
    detail::write_double(os, r.reward);
    os << ',';
    detail::write_double(os, r.baseline);
    for (const auto* v : {&r.w, &r.z}) {
      for (Index i = 0; i < v->size(); ++i) {
        os << ',';
        detail::write_double(os, (*v)(i));
      }
    }
    os << ',' << to_string(r.status) << ',';
    detail::write_double(os, r.energy_j);
    os << ',';
    detail::write_double(os, r.distance_m);
    os << ',';
    for (char c : r.detail)
      os.put(c == ',' || c == '\n' ? ';' : c);
    os << '\n';
    if (!detail::write_all(m_log_fd, os.str()))
      detail::fail_io("cannot append to", m_log_path);
  }

  void write_checkpoint() {
    if (m_checkpoint_path.empty())
      return;
    auto& os = m_text;
    os.clear_text();
    save(os);
    detail::write_file_atomically(m_checkpoint_path, m_checkpoint_tmp, os.str());
  }

  void save(std::ostream& os) const {
    os << "wpg.checkpoint 2\n";
    os << "config " << m_params.config << '\n';
    detail::write_count(os, "trial", m_trial);
    detail::write_count(os, "consecutive_faults", static_cast<std::uint64_t>(m_consecutive_faults));
    os << "rng " << m_rng << '\n';
    m_optimizer.save(os);
    if constexpr (CheckpointableRig<Rig>) {
      os << "rig 1\n";
      m_rig.save(os);
    } else {
      os << "rig 0\n";
    }
  }

  void restore(std::istream& is) {
    const auto where = "checkpoint '" + m_checkpoint_path.string() + "'";
    if (const auto version = detail::read_count_field(is, "wpg.checkpoint"); version != 2) {
      throw FormatError(where + " has format version " + std::to_string(version) +
                        ", but this wpg reads version 2; finish that run with the wpg that "
                        "wrote it, or start a new run");
    }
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
    detail::expect_key(is, "rng");
    Rng rng;
    if (!(is >> rng))
      throw FormatError(where + " holds a corrupt generator state");
    Optimizer optimizer = m_optimizer;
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
    m_consecutive_faults = static_cast<int>(faults);
    m_rng = rng;
    m_optimizer = std::move(optimizer);
  }

  Rig& m_rig;
  SymmetricStroke m_stroke;
  Optimizer m_optimizer;
  LearnerParams m_params;
  CostOfTransport m_reward;
  SafetyEnvelope m_envelope;
  Rng m_rng;
  RunRequest m_request{};
  std::uint64_t m_trial = 0;
  /// Recoverable rig faults in a row up to the last trial, always below max_consecutive_faults
  /// (update_fault_streak()); checkpointed, so that a resumed run stops where an uninterrupted
  /// one would.
  int m_consecutive_faults = 0;
  bool m_resumed = false;
  std::vector<double> m_setpoints;
  StrokeRecord m_record;
  TrialResult m_result;
  detail::TextStream m_text;
  std::filesystem::path m_log_path, m_checkpoint_path, m_checkpoint_tmp;
  bool m_overwrite_log = false;
  int m_log_fd = -1;
};

}  // namespace wpg
