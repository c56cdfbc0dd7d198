// Eligibility traces of WeightPerturbation (paper sec. 6.3) and TimedStroke, the adaptor that
// learns the period and the amplitude (sec. 6.1), alone and through the Learner.
#include <cmath>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "analytic_rig.hpp"
#include "support/temp_dir.hpp"
#include <wpg/wpg.hpp>

namespace test_traces_timing {

using wpg::testing::AnalyticRig;
using wpg::testing::read;
using wpg::testing::TempDir;

double linear_reward(const wpg::Vector<4>& w) {
  return 2.0 * w(0) - w(1) + 0.5 * w(3);
}

// Each update against the trace recomputed from the reported perturbations, e <- gamma e + z and
// dw = eta (J - b) e, for gamma = 0.5; and gamma = 0 against today's update, bit for bit.
TEST(EligibilityTrace, UpdatesAlongTheDecayedSumOfPerturbations) {
  const wpg::Vector<4> w0(1.0, 0.5, -0.2, 0.3);
  const wpg::WeightPerturbationParams<4> traced{
      .learning_rate = 0.3, .goal = wpg::Goal::maximize, .trace_decay = 0.5};
  wpg::ShellWeightPerturbation<4> wp(w0, wpg::ShellSampler<4>(0.1), traced);
  wpg::Rng rng(11);
  wpg::Vector<4> e = wpg::Vector<4>::Zero();
  for (int i = 0; i < 50; ++i) {
    const wpg::Vector<4> w = wp.parameters();
    const double J = linear_reward(wp.ask(rng));
    wp.tell(J);
    e = 0.5 * e + wp.perturbation();
    const wpg::Vector<4> step = 0.3 * (J - wp.last_baseline()) * e;
    ASSERT_LT((wp.last_step() - step).norm(), 1e-15) << "update " << i;
    ASSERT_LT((wp.parameters() - (w + step)).norm(), 1e-15) << "update " << i;
    ASSERT_LT((wp.trace() - e).norm(), 1e-15);
  }

  wpg::WeightPerturbationParams<4> plain = traced;
  plain.trace_decay = 0.0;
  wpg::ShellWeightPerturbation<4> zero(w0, wpg::ShellSampler<4>(0.1), plain);
  wpg::ShellWeightPerturbation<4> today(w0, wpg::ShellSampler<4>(0.1),
                                        {.learning_rate = 0.3, .goal = wpg::Goal::maximize});
  wpg::Rng rng_a(3), rng_b(3);
  for (int i = 0; i < 200; ++i) {
    zero.tell(linear_reward(zero.ask(rng_a)));
    today.tell(linear_reward(today.ask(rng_b)));
  }
  EXPECT_EQ(zero.parameters(), today.parameters());  // bit for bit
  std::ostringstream a, b;
  zero.save(a);
  today.save(b);
  EXPECT_EQ(a.str(), b.str());
  EXPECT_EQ(a.str().find("trace"), std::string::npos);  // the state text of before traces
}

TEST(EligibilityTrace, IsSavedAndRestoredAndValidated) {
  const wpg::WeightPerturbationParams<4> params{
      .learning_rate = 0.3, .goal = wpg::Goal::maximize, .trace_decay = 0.9};
  const wpg::Vector<4> w0(1.0, 0.5, -0.2, 0.3);
  wpg::ShellWeightPerturbation<4> wp(w0, wpg::ShellSampler<4>(0.1), params);
  wpg::Rng rng(5);
  for (int i = 0; i < 20; ++i)
    wp.tell(linear_reward(wp.ask(rng)));
  std::stringstream text;
  wp.save(text);
  ASSERT_NE(text.str().find("trace"), std::string::npos);
  wpg::ShellWeightPerturbation<4> restored(w0, wpg::ShellSampler<4>(0.1), params);
  restored.load(text);
  EXPECT_EQ(restored.trace(), wp.trace());
  wpg::Rng rng_copy = rng;
  for (int i = 0; i < 20; ++i) {
    wp.tell(linear_reward(wp.ask(rng)));
    restored.tell(linear_reward(restored.ask(rng_copy)));
  }
  EXPECT_EQ(restored.parameters(), wp.parameters());
  for (double bad : {-0.1, 1.0, std::nan("")}) {
    wpg::WeightPerturbationParams<4> p = params;
    p.trace_decay = bad;
    EXPECT_THROW(wpg::ShellWeightPerturbation<4>(w0, wpg::ShellSampler<4>(0.1), p),
                 wpg::InvalidArgument)
        << bad;
  }
}

using TracedOptimizer = wpg::ShellWeightPerturbation<5>;
using TracedLearner =
    wpg::Learner<AnalyticRig, wpg::SymmetricStroke, wpg::CostOfTransport, TracedOptimizer>;

TracedOptimizer traced_optimizer() {
  const auto w0 = wpg::SymmetricStroke::square();
  return TracedOptimizer(w0, wpg::ShellSampler<5>(0.04 * w0.norm()),
                         {.learning_rate = 0.05,
                          .goal = wpg::Goal::maximize,
                          .fixed_norm = w0.norm(),
                          .trace_decay = 0.9});
}

// Stopped after 40 of 100 trials (as a kill after a checkpoint leaves it) and resumed in a fresh
// learner, a traced run writes the same log and checkpoint, byte for byte, as one never stopped.
TEST(EligibilityTrace, ATracedRunResumesBitIdentically) {
  TempDir dir;
  const wpg::SymmetricStroke stroke({.amplitude_m = 0.03, .period_s = 1.0});
  const wpg::LearnerParams params{.trials = 100, .durable = false, .config = "traced"};
  AnalyticRig rig_a;
  TracedLearner whole(rig_a, stroke, traced_optimizer(), params);
  whole.set_log(dir.path / "a.csv");
  whole.set_checkpoint(dir.path / "a.ckpt");
  whole.run();
  {
    AnalyticRig rig_b;
    TracedLearner first(rig_b, stroke, traced_optimizer(), params);
    first.set_log(dir.path / "b.csv");
    first.set_checkpoint(dir.path / "b.ckpt");
    first.run([](const wpg::TrialResult& r) { return r.trial < 40; });
  }
  AnalyticRig rig_c;
  TracedLearner resumed(rig_c, stroke, traced_optimizer(), params);
  resumed.set_log(dir.path / "b.csv");
  resumed.set_checkpoint(dir.path / "b.ckpt");
  resumed.resume();
  EXPECT_EQ(resumed.trials_done(), 40u);
  resumed.run();
  EXPECT_EQ(read(dir.path / "b.csv"), read(dir.path / "a.csv"));
  EXPECT_EQ(read(dir.path / "b.ckpt"), read(dir.path / "a.ckpt"));
  EXPECT_NE(read(dir.path / "a.ckpt").find("trace"), std::string::npos);
}

const wpg::SymmetricStroke kShape({.amplitude_m = 0.03, .period_s = 1.0});
const wpg::TimedStroke<wpg::SymmetricStroke> kTimed(kShape, {.period_s = wpg::Bounds{0.8, 1.6},
                                                             .amplitude_m = wpg::Bounds{0.02, 0.04},
                                                             .scale = 2.0,
                                                             .sample_rate_hz = 200.0});

TEST(TimedStroke, PlaysTheShapeAtItsPeriodAndAmplitudeWithScaledExactPeaks) {
  const wpg::Vector<5> shape(0.3, -1.0, 2.0, 0.1, 0.7);
  const auto inner = kShape.waveform(shape);
  const Eigen::VectorXd w = kTimed.parameters(shape, 1.3, 0.025);
  ASSERT_EQ(w.size(), 7);
  EXPECT_DOUBLE_EQ(w(5), 2.0 * 0.5 / 0.8);
  EXPECT_DOUBLE_EQ(w(6), 2.0 * 0.25);
  const auto z = kTimed.waveform(w);
  EXPECT_DOUBLE_EQ(z.period(), 1.3);
  for (double t : {0.0, 0.1, 0.37, 0.9, 1.29}) {
    EXPECT_NEAR(z(t), 0.025 / 0.03 * inner(t / 1.3), 1e-16);
    EXPECT_NEAR(z.velocity(t), 0.025 / 0.03 / 1.3 * inner.velocity(t / 1.3), 1e-15);
    EXPECT_NEAR(z.acceleration(t), 0.025 / 0.03 / 1.69 * inner.acceleration(t / 1.3), 1e-13);
  }
  EXPECT_NEAR(z.amplitude(), 0.025, 1e-17);
  EXPECT_NEAR(z.peak_velocity(), inner.peak_velocity() * 0.025 / 0.03 / 1.3, 1e-15);
  EXPECT_NEAR(z.peak_acceleration(), inner.peak_acceleration() * 0.025 / 0.03 / 1.69, 1e-13);
}

TEST(TimedStroke, ProjectsACandidateOntoTheBoundsAndRoundsThePeriodToASample) {
  Eigen::VectorXd w = kTimed.parameters(wpg::SymmetricStroke::sine(), 1.0, 0.03);
  w(5) = 2.7;   // beyond the upper bound of T
  w(6) = -0.4;  // below the lower bound of A
  auto z = kTimed.waveform(w);
  EXPECT_EQ(z.period(), 1.6);
  EXPECT_NEAR(z.amplitude(), 0.02, 1e-17);
  w(5) = 2.0 * (1.0123 - 0.8) / 0.8;  // 1.0123 s is 202.46 samples at 200 Hz: plays 1.01 s
  z = kTimed.waveform(w);
  EXPECT_NEAR(z.period(), 1.01, 1e-15);
  EXPECT_EQ(AnalyticRig().info().samples_per_period(z.period()), 202u);
  EXPECT_EQ(kTimed.lower_bound().tail(2), Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(kTimed.upper_bound().tail(2), Eigen::Vector2d(2.0, 2.0));
  EXPECT_TRUE(std::isinf(kTimed.lower_bound()(0)));
  EXPECT_THROW((void)kTimed.parameters(wpg::SymmetricStroke::sine(), 1.7, 0.03),
               wpg::InvalidArgument);
  EXPECT_THROW((void)kTimed.waveform(Eigen::VectorXd::Ones(6)), wpg::InvalidArgument);
  EXPECT_THROW(wpg::TimedStroke(kShape, {}), wpg::InvalidArgument);  // nothing to learn
  EXPECT_THROW(wpg::TimedStroke(kShape, {.period_s = wpg::Bounds{1.0, 0.9}}), wpg::InvalidArgument);
  EXPECT_THROW(  // 1.0025 s is not a whole number of samples at 200 Hz
      wpg::TimedStroke(kShape, {.period_s = wpg::Bounds{1.0025, 1.5}, .sample_rate_hz = 200.0}),
      wpg::InvalidArgument);
  const wpg::TimedStroke<wpg::SymmetricStroke> period_only(kShape,
                                                           {.period_s = wpg::Bounds{0.8, 1.6}});
  EXPECT_EQ(period_only.dimension(), 6);
  EXPECT_NEAR(period_only.waveform(period_only.parameters(kShape.square(), 1.2, 0.0)).amplitude(),
              0.03, 1e-17);
}

// On AnalyticRig the reward is proportional to <|z'|> / <z'^2>, so to T / A at a fixed shape
// (paper sec. 7): learning drives T to its upper bound and A to its lower one. The log holds the
// period and amplitude each trial played, all inside the bounds.
TEST(TimedStroke, LearnsTheLongestPeriodAndSmallestAmplitudeOnTheAnalyticRig) {
  TempDir dir;
  using Optimizer = wpg::ShellWeightPerturbation<>;
  using Learner = wpg::Learner<AnalyticRig, wpg::TimedStroke<wpg::SymmetricStroke>,
                               wpg::CostOfTransport, Optimizer>;
  const Eigen::VectorXd w0 = kTimed.parameters(wpg::SymmetricStroke::square(), 1.0, 0.03);
  AnalyticRig rig;
  // eta (J - b) of order 5 |dJ| / J: a step of about a tenth of the bound range per update.
  const double start = rig.reward_of(kTimed.waveform(w0));
  Optimizer optimizer(w0, wpg::ShellSampler<>(7, 0.3),
                      {.learning_rate = 5.0 / start,
                       .goal = wpg::Goal::maximize,
                       .lower_bound = kTimed.lower_bound(),
                       .upper_bound = kTimed.upper_bound()});
  Learner learner(rig, kTimed, std::move(optimizer), {.trials = 150, .durable = false});
  learner.set_log(dir.path / "log.csv");
  learner.run();
  const auto rows = wpg::TrialLog::read(dir.path / "log.csv");
  ASSERT_EQ(rows.size(), 150u);
  EXPECT_NE(learner.log_header().find(",z7,period_s,amplitude_m,status"), std::string::npos);
  for (const auto& row : rows) {
    ASSERT_GE(row.period_s, 0.8);
    ASSERT_LE(row.period_s, 1.6);
    ASSERT_GE(row.amplitude_m, 0.02 - 1e-17);
    ASSERT_LE(row.amplitude_m, 0.04 + 1e-17);
  }
  const auto played = kTimed.waveform(learner.optimizer().parameters());
  EXPECT_GE(played.period(), 0.95 * 1.6);
  EXPECT_LT(played.amplitude(), 1.05 * 0.02);
}

}  // namespace test_traces_timing
