// The same wpg::Learner over a policy, a reward and a rig that are not the heaving plate's: a
// symmetric stroke of any number of knots, the mean forward speed (paper sec. 3.1) and the
// towing carriage of examples/carriage_rig.hpp. Each learns, is held to its envelope, writes its
// log and checkpoint, and resumes bit for bit.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "../examples/carriage_rig.hpp"
#include "../examples/own_parts.hpp"
#include "analytic_rig.hpp"
#include "support/temp_dir.hpp"
#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;
using wpg::testing::AnalyticRig;
using wpg::testing::lines;
using wpg::testing::read;
using wpg::testing::TempDir;
using Rows = std::vector<wpg::TrialLog::Row>;

// The policy and reward of examples/own_parts.hpp, at the stroke's default amplitude and period.
constexpr double kAmplitude_m = 0.03, kPeriod_s = 1.0;
template <int P>
own::SymmetricSplineStroke<P> spline_stroke() {
  return {kAmplitude_m, kPeriod_s};
}
using own::MeanForwardSpeed;

// A rig with events injected at chosen calls of run(): a NaN in x after the run, or an exception
// thrown before it. The call count is part of its state, so a resumed run injects them at the
// same trials.
template <class Rig>
struct Instrumented {
  Rig rig{};
  std::uint64_t nan_at = 0, fail_at = 0, calls = 0;  // 1-based calls of run(); 0: never
  std::exception_ptr failure = nullptr;
  int stops = 0;

  const wpg::RigInfo& info() const { return rig.info(); }
  wpg::RigStatus run(std::span<const double> s, const wpg::RunRequest& q, wpg::StrokeRecord& r) {
    if (++calls == fail_at)
      std::rethrow_exception(failure);
    const wpg::RigStatus status = rig.run(s, q, r);
    if (calls == nan_at)
      r.x_rad(r.size() / 2) = std::numeric_limits<double>::quiet_NaN();
    return status;
  }
  wpg::RigStatus stop() {
    ++stops;
    return rig.stop();
  }
  void save(std::ostream& os) const {
    os << "calls " << calls << '\n';
    rig.save(os);
  }
  void load(std::istream& is) {
    std::string key;
    if (!(is >> key >> calls) || key != "calls")
      throw wpg::FormatError("Instrumented: no call count");
    rig.load(is);
  }
};

template <int N>
wpg::ShellWeightPerturbation<N> shell_wp(const wpg::Vector<N>& w0, double radius, double eta) {
  return {w0,
          wpg::ShellSampler<N>(radius * w0.norm()),
          {.learning_rate = eta, .goal = wpg::Goal::maximize, .fixed_norm = w0.norm()}};
}

// Mean reward of the ok trials among rows [begin, end).
double mean_reward(const Rows& rows, std::size_t begin, std::size_t end) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = begin; i < end; ++i) {
    if (rows[i].status == "ok")
      sum += rows[i].reward, ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

// Runs make(rig, params) on a rig from make_rig() uninterrupted, and again stopped by its
// callback after `kill_at` trials, with the next log row and half of the one after appended (as
// a kill between log and checkpoint leaves them), then resumed by a fresh learner on a fresh
// rig. Expects the log and the checkpoint to be written, and the two runs' logs, checkpoints
// and final parameters to be identical. Returns the rows of the log.
template <class MakeRig, class MakeLearner>
Rows expect_exact_resume(const fs::path& dir, MakeRig make_rig, MakeLearner make,
                         wpg::LearnerParams params, std::uint64_t kill_at) {
  params.config = "resume-test";
  auto rig_a = make_rig();
  auto whole = make(rig_a, params);
  whole.set_log(dir / "a.csv");
  whole.set_checkpoint(dir / "a.ckpt");
  EXPECT_EQ(whole.run().reason, wpg::StopReason::completed);
  EXPECT_EQ(rig_a.stops, 1);  // brought to rest at the end
  const std::vector<std::string> rows = lines(dir / "a.csv");
  EXPECT_EQ(rows.size(), params.trials + 1);
  EXPECT_EQ(rows[0], whole.log_header());
  EXPECT_NE(read(dir / "a.ckpt").find("\ntrial " + std::to_string(params.trials) + "\n"),
            std::string::npos);
  {
    auto rig_b = make_rig();
    auto first = make(rig_b, params);
    first.set_log(dir / "b.csv");
    first.set_checkpoint(dir / "b.ckpt");
    EXPECT_EQ(first.run([&](const wpg::TrialResult& r) { return r.trial < kill_at; }).trials,
              kill_at);
  }
  std::ofstream(dir / "b.csv", std::ios::app)
      << rows[kill_at + 1] << '\n'
      << rows[kill_at + 2].substr(0, rows[kill_at + 2].size() / 2);
  auto rig_c = make_rig();
  auto resumed = make(rig_c, params);
  resumed.set_log(dir / "b.csv");
  resumed.set_checkpoint(dir / "b.ckpt");
  resumed.resume();
  EXPECT_EQ(resumed.trials_done(), kill_at);
  EXPECT_EQ(resumed.run().reason, wpg::StopReason::completed);
  // Whole files compared, without printing them on failure.
  EXPECT_TRUE(read(dir / "b.csv") == read(dir / "a.csv")) << "the resumed log differs";
  EXPECT_TRUE(read(dir / "b.ckpt") == read(dir / "a.ckpt")) << "the resumed checkpoint differs";
  EXPECT_EQ(resumed.optimizer().parameters(), whole.optimizer().parameters());
  return wpg::TrialLog::read(dir / "a.csv");
}

// With the envelope's |z''| limit at the median peak of the learner's first candidates, those
// beyond it are logged as rejected and never reach the rig, while the others run.
template <class MakeRig, class MakeLearner>
void expect_envelope_rejects(MakeRig make_rig, MakeLearner make, wpg::LearnerParams params) {
  auto rig = make_rig();
  wpg::SafetyEnvelopeParams envelope = wpg::default_envelope(rig.info().limits);
  {
    auto probe = make(rig, params);
    auto optimizer = probe.optimizer();
    wpg::Rng rng(params.seed);
    std::vector<double> peaks;
    for (int i = 0; i < 41; ++i, optimizer.discard())
      peaks.push_back(probe.policy().waveform(optimizer.ask(rng)).peak_acceleration());
    std::nth_element(peaks.begin(), peaks.begin() + 20, peaks.end());
    envelope.max_abs_acceleration_m_s2 = peaks[20];
  }
  params.trials = 40;
  params.envelope = envelope;
  auto learner = make(rig, params);
  std::string detail;
  const auto summary = learner.run([&](const wpg::TrialResult& r) {
    if (r.status == wpg::TrialStatus::rejected)
      detail = r.detail;
    return true;
  });
  EXPECT_GT(summary.rejected, 0u);
  EXPECT_GT(summary.ok, 0u);
  EXPECT_EQ(rig.calls, summary.ok + summary.invalid + summary.faults);
  EXPECT_NE(detail.find("peak |z''|"), std::string::npos) << detail;
}

// (a) The policy's dimension reaches the log and the optimiser; learning on AnalyticRig raises
// the cost-of-transport reward by `margin` from the first 50 trials to the last 50, to within
// 15 % of the bound that no stroke beats, the triangle's m g r kappa T / (4 A c).
template <int P>
void learn_spline_stroke(const fs::path& dir, double margin) {
  const auto make_rig = [] { return Instrumented<AnalyticRig>{}; };
  const auto make = [](auto& rig, const wpg::LearnerParams& params) {
    return wpg::Learner(rig, spline_stroke<P>(), shell_wp<P>(wpg::Vector<P>::Ones(), 0.05, 0.05),
                        params);
  };
  const wpg::LearnerParams params{.trials = 300, .seed = 3, .durable = false};
  const Rows rows = expect_exact_resume(dir, make_rig, make, params, 120);
  std::string header = "trial,reward,baseline";
  for (const char* prefix : {",w", ",z"})
    for (int i = 1; i <= P; ++i)
      header += prefix + std::to_string(i);
  const std::vector<std::string> text = lines(dir / "a.csv");
  EXPECT_EQ(text[0], header + ",status,energy_j,distance_m,detail");
  for (const std::string& row : text)
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 2 * P + 6) << row;
  for (const auto& row : rows)
    EXPECT_EQ(row.status, "ok") << row.trial << ": " << row.detail;
  const double first = mean_reward(rows, 0, 50), last = mean_reward(rows, 250, 300);
  EXPECT_GT(last, first + margin) << first << " -> " << last;
  const wpg::RigInfo info = AnalyticRig().info();
  const double optimum = info.plate_mass_kg * wpg::kStandardGravity * info.lever_radius_m *
                         AnalyticRig::kKappa * kPeriod_s /
                         (4.0 * kAmplitude_m * AnalyticRig::kDrag);
  EXPECT_GT(last, 0.85 * optimum);
  EXPECT_LT(last, 1.01 * optimum);
  expect_envelope_rejects(make_rig, make, params);
}

TEST(LearnerGeneric, SplineStrokeOfFiveParametersIsThePapersStroke) {
  const wpg::SymmetricStroke paper;
  const auto mine = spline_stroke<5>();
  const wpg::Vector<5> w = wpg::SymmetricStroke::sine() + 0.3 * wpg::SymmetricStroke::square();
  const auto a = paper.waveform(w);
  const auto b = mine.waveform(w);
  for (double t = 0.0; t < 1.0; t += 0.01)
    EXPECT_EQ(a(t), b(t)) << t;
  EXPECT_EQ(a.amplitude(), b.amplitude());
  EXPECT_EQ(a.peak_velocity(), b.peak_velocity());
  EXPECT_EQ(a.peak_acceleration(), b.peak_acceleration());
}

TEST(LearnerGeneric, LearnsAStrokeOfThreeParameters) {
  TempDir dir;
  learn_spline_stroke<3>(dir.path, 20.0);  // measured 228.2 -> 270.0 (optimum 294.2)
}

TEST(LearnerGeneric, LearnsAStrokeOfNineParameters) {
  TempDir dir;
  learn_spline_stroke<9>(dir.path, 100.0);  // measured 111.0 -> 267.1
}

// (b) A reward of one's own, on MockPlate: its diagnostic becomes a log column, a record it
// cannot score is an invalid_measurement that the run survives, and learning increases it.
TEST(LearnerGeneric, LearnsARewardOfItsOwn) {
  TempDir dir;
  const auto make_rig = [] { return Instrumented<wpg::MockPlate>{.nan_at = 150}; };
  const auto make = [](auto& rig, const wpg::LearnerParams& params) {
    return wpg::Learner(rig, wpg::SymmetricStroke(),
                        shell_wp<5>(wpg::SymmetricStroke::sine(), 0.05, 2.0), params,
                        MeanForwardSpeed(rig.info().lever_radius_m));
  };
  const wpg::LearnerParams params{.trials = 300, .seed = 5, .durable = false};
  const Rows rows = expect_exact_resume(dir.path, make_rig, make, params, 100);
  EXPECT_EQ(lines(dir.path / "a.csv")[0],
            "trial,reward,baseline,w1,w2,w3,w4,w5,z1,z2,z3,z4,z5,status,distance_m,detail");
  std::size_t invalid = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].status == "ok") {
      EXPECT_EQ(rows[i].diagnostics.size(), 1u);
      EXPECT_NEAR(rows[i].reward, rows[i].diagnostics[0] / 0.999, 1e-12);  // (n - 1) / f_s
    } else if (rows[i].status == "invalid_measurement") {
      ++invalid;
      EXPECT_EQ(rows[i].detail, "MeanForwardSpeed: x_rad[500] is not finite");
      EXPECT_EQ(rows[i].w, rows[i - 1].w);
      EXPECT_EQ(rows.at(i + 1).status, "ok");  // the run goes on
    }
  }
  EXPECT_EQ(invalid, 1u);
  const double first = mean_reward(rows, 0, 50), last = mean_reward(rows, 250, 300);
  EXPECT_GT(last, first + 0.3) << first << " -> " << last;  // measured 0.717 -> 1.254 m/s
  // The plate's true steady speed (its model state, without sensors) grew too.
  const wpg::SymmetricStroke stroke;
  const auto speed = [&](const wpg::Vector<5>& w) {
    return wpg::steady_state_truth({}, stroke.waveform(w), 1.0)->mean_angular_speed_rad_s;
  };
  EXPECT_GT(speed(rows.back().w), 1.5 * speed(wpg::SymmetricStroke::sine()));  // 1.76 -> 3.44
  expect_envelope_rejects(make_rig, make, params);
}

// (c) The towing carriage of examples/carriage_rig.hpp, learning its cost of transport.
TEST(LearnerGeneric, LearnsOnTheTowingCarriage) {
  TempDir dir;
  const auto make_rig = [] { return Instrumented<CarriageRig>{}; };
  const auto make = [](auto& rig, const wpg::LearnerParams& params) {
    const auto w0 = wpg::SymmetricStroke::square();
    return wpg::Learner(rig, wpg::SymmetricStroke(),
                        wpg::StrokeLearningParams{}.shell_optimizer(w0), params);
  };
  const wpg::LearnerParams params{.trials = 200, .seed = 7, .durable = false};
  const Rows rows = expect_exact_resume(dir.path, make_rig, make, params, 80);
  const double first = mean_reward(rows, 0, 50), last = mean_reward(rows, 150, 200);
  EXPECT_EQ(
      lines(dir.path / "a.csv")[0],
      "trial,reward,baseline,w1,w2,w3,w4,w5,z1,z2,z3,z4,z5,status,energy_j,distance_m,detail");
  EXPECT_GT(last, first + 2.0) << first << " -> " << last;  // measured 4.85 -> 8.30
  // With quadratic thrust and drag, a constant |z'| (the triangle) is the drag-only optimum; added
  // mass rounds its corners. The learned stroke is close to it (cosine 0.998), the square is not.
  const wpg::Vector<5> triangle = wpg::SymmetricStroke::triangle().normalized();
  EXPECT_LT(wpg::SymmetricStroke::square().normalized().dot(triangle), 0.93);
  EXPECT_GT(rows.back().w.normalized().dot(triangle), 0.98);
  expect_envelope_rejects(make_rig, make, params);
}

TEST(LearnerGeneric, AStrokeTheCarriageRefusesIsLoggedAsRejected) {
  TempDir dir;
  const wpg::SymmetricStroke stroke;
  const auto w0 = wpg::SymmetricStroke::square();
  CarriageRigParams limited;
  limited.limits.max_abs_acceleration_m_s2 = stroke.waveform(w0).peak_acceleration();
  Instrumented<CarriageRig> rig{.rig = CarriageRig(limited)};
  wpg::Learner learner(rig, stroke, wpg::StrokeLearningParams{}.shell_optimizer(w0),
                       wpg::LearnerParams{.trials = 40, .envelope = wpg::SafetyEnvelopeParams{}});
  learner.set_log(dir.path / "log.csv");
  const auto summary = learner.run();
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_GT(summary.rejected, 0u);
  EXPECT_GT(summary.ok, 0u);
  EXPECT_EQ(rig.calls, 40u);  // all passed the envelope; the rig refused some before moving
  const Rows rows = wpg::TrialLog::read(dir.path / "log.csv");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].status == "rejected") {
      EXPECT_NE(rows[i].detail.find("limits.max_abs_acceleration_m_s2"), std::string::npos);
      EXPECT_EQ(rows[i].w, rows[i - 1].w);
    }
  }
}

TEST(LearnerGeneric, AnyOtherErrorOfTheRigStopsItAndReachesTheCaller) {
  TempDir dir;
  const auto expect_propagates = [&](auto error) {
    Instrumented<CarriageRig> rig{.fail_at = 3, .failure = std::make_exception_ptr(error)};
    const auto w0 = wpg::SymmetricStroke::square();
    wpg::Learner learner(rig, wpg::SymmetricStroke(),
                         wpg::StrokeLearningParams{}.shell_optimizer(w0),
                         wpg::LearnerParams{.trials = 10});
    learner.set_log(dir.path / "log.csv", true);
    learner.set_checkpoint(dir.path / "run.ckpt");
    EXPECT_THROW(learner.run(), decltype(error));
    EXPECT_EQ(rig.stops, 1);
    EXPECT_EQ(learner.trials_done(), 2u);
    EXPECT_EQ(lines(dir.path / "log.csv").size(), 3u);
    EXPECT_NE(read(dir.path / "run.ckpt").find("\ntrial 2\n"), std::string::npos);
  };
  expect_propagates(wpg::InvalidArgument("injected: the base of TrajectoryRejected, not it"));
  expect_propagates(std::runtime_error("injected: a driver's own error"));
}

}  // namespace
