// The Learner's own cost per trial, without the rig (target <= 100 us, docs/performance.md,
// "Learning"). A RecordedRig replays one real MockPlate record, so a trial measures exactly the
// learner's side: ask + waveform + safety check + sampling + reward + tell, plus the CSV log row
// and the checkpoint rewrite when they are on. For scale, the same trial on MockPlate itself, and
// the pieces of the pipeline on their own.
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>

#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;
using Parameters = wpg::SymmetricStroke::Parameters;
using Optimizer = wpg::ShellWeightPerturbation<5>;

/// One one-flap record of the triangle preset on MockPlate (after 10 settling periods).
const wpg::StrokeRecord& recorded_flap() {
  static const wpg::StrokeRecord record = [] {
    wpg::MockPlate plate({.seed = 1});
    const auto z = wpg::SymmetricStroke().waveform(wpg::SymmetricStroke::triangle());
    std::vector<double> setpoints;
    wpg::sample_trajectory(z, z.period(), plate.info(), setpoints);
    wpg::StrokeRecord r;
    if (!plate.run(setpoints, {.period_s = z.period(), .periods = 1, .settling_periods = 10}, r))
      std::abort();
    return r;
  }();
  return record;
}

/// A RigInterface that does no work: every run() hands back the pre-recorded flap (a copy into
/// the caller's storage, which allocates nothing once sized).
class RecordedRig {
 public:
  const wpg::RigInfo& info() const noexcept { return m_info; }
  wpg::RigStatus run(std::span<const double> /*setpoints*/, const wpg::RunRequest& /*request*/,
                     wpg::StrokeRecord& record) {
    record = recorded_flap();
    return {};
  }
  wpg::RigStatus stop() { return {}; }

 private:
  wpg::RigInfo m_info = wpg::MockPlate().info();
};
static_assert(wpg::RigInterface<RecordedRig>);

/// A fresh temporary directory, removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    const char* base = std::getenv("WPG_BENCH_DIR");
    std::string pattern = ((base != nullptr ? fs::path(base) : fs::temp_directory_path()) /
                           "wpg-bench-learner-XXXXXX")
                              .string();
    if (::mkdtemp(pattern.data()) == nullptr)
      std::abort();
    path = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// Runs one trial per iteration of `learner` (a run that a callback stops after each trial).
template <class Learner>
void trials(benchmark::State& state, Learner& learner) {
  const wpg::TrialCallback one = [](const wpg::TrialResult&) { return false; };
  for (auto _ : state) {
    const auto summary = learner.run(one);
    benchmark::DoNotOptimize(summary.trials);
  }
  state.SetItemsProcessed(state.iterations());
}

/// Files synced or not (LearnerParams::durable): off unless a benchmark measures the sync.
wpg::LearnerParams endless(bool durable = false) {
  return {.trials = std::numeric_limits<std::uint64_t>::max(), .durable = durable};
}

/// Arg 0: bit 0 = CSV log on, bit 1 = checkpoint on.
void BM_LearnerTrialOverhead(benchmark::State& state) {
  const auto w0 = wpg::SymmetricStroke::square();
  RecordedRig rig;
  wpg::Learner learner(rig, wpg::SymmetricStroke(), wpg::StrokeLearningParams{}.shell_optimizer(w0),
                       endless());
  const TempDir dir;
  const auto files = state.range(0);
  if (files & 1)
    learner.set_log(dir.path / "log.csv");
  if (files & 2)
    learner.set_checkpoint(dir.path / "log.csv.ckpt");
  state.SetLabel(std::string(files & 1 ? "log" : "no log") + ", " +
                 (files & 2 ? "checkpoint" : "no checkpoint"));
  trials(state, learner);
}
BENCHMARK(BM_LearnerTrialOverhead)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

/// The same trial with log and checkpoint, durable (arg 1: fsync of the log row, the checkpoint
/// and its directory before the next trial, as on a rig) or not (arg 0), in a directory of
/// $WPG_BENCH_DIR (default: the system's temporary directory), so that the file system measured
/// can be chosen.
void BM_LearnerTrialDurable(benchmark::State& state) {
  const auto w0 = wpg::SymmetricStroke::square();
  RecordedRig rig;
  const bool durable = state.range(0) == 1;
  wpg::Learner learner(rig, wpg::SymmetricStroke(), wpg::StrokeLearningParams{}.shell_optimizer(w0),
                       endless(durable));
  const TempDir dir;
  learner.set_log(dir.path / "log.csv");
  learner.set_checkpoint(dir.path / "log.csv.ckpt");
  state.SetLabel(durable ? "durable (fsync)" : "not durable");
  trials(state, learner);
}
BENCHMARK(BM_LearnerTrialDurable)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

/// For scale: a whole one-flap trial on MockPlate (rig simulation included), files on.
void BM_LearnerTrialOnMockPlate(benchmark::State& state) {
  const auto w0 = wpg::SymmetricStroke::square();
  wpg::MockPlate plate({.seed = 1});
  wpg::Learner learner(plate, wpg::SymmetricStroke(),
                       wpg::StrokeLearningParams{}.shell_optimizer(w0), endless());
  const TempDir dir;
  learner.set_log(dir.path / "log.csv");
  learner.set_checkpoint(dir.path / "log.csv.ckpt");
  trials(state, learner);
}
BENCHMARK(BM_LearnerTrialOnMockPlate)->Unit(benchmark::kMicrosecond);

// The pieces of a trial on their own.

void BM_PieceAskTell(benchmark::State& state) {
  Optimizer wp = wpg::StrokeLearningParams{}.shell_optimizer(wpg::SymmetricStroke::square());
  wpg::Rng rng(1);
  double reward = 2.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(wp.ask(rng).data());
    wp.tell(reward);
    reward = reward == 2.0 ? 2.1 : 2.0;
  }
}
BENCHMARK(BM_PieceAskTell);

void BM_PieceWaveformSafetySampling(benchmark::State& state) {
  const wpg::SymmetricStroke stroke;
  const wpg::SafetyEnvelope envelope{wpg::SafetyEnvelopeParams{}};
  const RecordedRig rig;
  const Parameters w = wpg::SymmetricStroke::triangle();
  std::vector<double> setpoints;
  for (auto _ : state) {
    const auto z = stroke.waveform(w);
    benchmark::DoNotOptimize(envelope.check(z));
    wpg::sample_trajectory(z, z.period(), rig.info(), setpoints);
    benchmark::DoNotOptimize(setpoints.data());
  }
  state.SetLabel(std::to_string(setpoints.size()) + " setpoints");
}
BENCHMARK(BM_PieceWaveformSafetySampling)->Unit(benchmark::kMicrosecond);

void BM_PieceReward(benchmark::State& state) {
  const RecordedRig rig;
  wpg::CostOfTransport reward(
      {.plate_mass_kg = rig.info().plate_mass_kg, .lever_radius_m = rig.info().lever_radius_m});
  const wpg::StrokeRecord& record = recorded_flap();
  for (auto _ : state)
    benchmark::DoNotOptimize(reward.reward(record));
  state.SetLabel(std::to_string(record.z_measured_m.size()) + " samples");
}
BENCHMARK(BM_PieceReward)->Unit(benchmark::kMicrosecond);

}  // namespace
