// SnrTunedWeightPerturbation (the SNR-tuned radius and the reward normalisation), the Learner's
// evaluation trials and true_reward column, and MockPlate's noise scale.
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_rig.hpp"
#include "support/temp_dir.hpp"
#include <wpg/wpg.hpp>

namespace test_snr_tuned {

namespace fs = std::filesystem;

/// The radius the controller with `params` settles on for J(w) = (h/2)|w|^2 + v held at w0 (a
/// learning rate of 1e-12 keeps w there), v ~ N(0, noise_variance), with wpg-learn's
/// moving-average baseline: the mean radius over trials 400..2000.
double settled_radius_at(const Eigen::VectorXd& w0, double h, double noise_variance, double init,
                         const wpg::SnrTunedParams& params) {
  using Tuned = wpg::SnrTunedWeightPerturbation<>;
  Tuned::Inner inner(w0, wpg::ShellSampler<>(w0.size(), init), {.learning_rate = 1e-12},
                     wpg::MovingAverageBaseline(wpg::StrokeLearningParams{}.baseline_gamma));
  Tuned tuned(std::move(inner), params);
  wpg::Rng rng(7);
  std::normal_distribution<double> noise(0.0, std::sqrt(noise_variance));
  double sum = 0.0;
  int count = 0;
  for (int t = 0; t < 2000; ++t) {
    const Eigen::VectorXd w = tuned.ask(rng);
    EXPECT_TRUE(tuned.try_tell(0.5 * h * w.squaredNorm() + noise(rng)));
    if (t >= 400) {
      sum += tuned.radius();
      ++count;
    }
  }
  return sum / count;
}

/// snr::optimal_shell() of the bowl at a point with gradient |g|, with the error the
/// moving-average baseline has while w stays there (docs/snr.md, "The tuned radius on the Fig. 4
/// bowl"): b averages the i.i.d. values J(w0 + z) with weights gamma (1 - gamma)^k, so its error
/// has the variance gamma / (2 - gamma) Var J, where Var J = (1 + delta^2) r^2 |g|^2 / N +
/// sigma_v^2 + h^2 delta^2 r^4 (the gradient's part at the dithered radii r (1 +- delta), the
/// noise, the dither's curvature part). The radius is the fixed point r = optimal_shell(e(r)).
double optimal_shell_with_moving_average(int n, double gradient_norm, double h, double variance) {
  const double gamma = wpg::StrokeLearningParams{}.baseline_gamma;
  const double delta = wpg::SnrTunedParams{}.dither;
  double r = 0.0;
  for (int i = 0; i < 50; ++i) {
    const double var_j = (1.0 + delta * delta) * r * r * gradient_norm * gradient_norm / n +
                         variance + h * h * delta * delta * std::pow(r, 4);
    r = wpg::snr::optimal_shell({.dim = n,
                                 .gradient_norm = gradient_norm,
                                 .curvature = h,
                                 .noise_variance = variance,
                                 .baseline_error = std::sqrt(gamma / (2.0 - gamma) * var_j)})
            .parameter;
  }
  return r;
}

// Paper Fig. 4's bowl (Hessian 2 I) at its point w0 = (1, 0, ...), |grad J| = 2 (docs/snr.md,
// "Paper Fig. 4 reproduced"), N = 2 and 5, sigma_v^2 = 0.1 and 0.65, from a start 5x too small
// and one 3x too large: the radius settles within 10 % of optimal_shell() with the
// moving-average baseline's error in s, with the defaults (the tuner as wpg-learn uses it: there
// |g|^2 = 4 >= 2 kappa s and the shrink as the gradient vanishes does not bind), and within 5 %
// with the shrink off (gradient_factor 1000).
TEST(SnrTuned, SettlesOnTheOptimalShellWithTheMovingAverageErrorAtTheFig4Point) {
  for (const int n : {2, 5}) {
    const Eigen::VectorXd w0 = Eigen::VectorXd::Unit(n, 0);
    for (const double variance : {0.1, 0.65}) {
      const double optimum = optimal_shell_with_moving_average(n, 2.0, 2.0, variance);
      for (const double init : {0.2 * optimum, 3.0 * optimum}) {
        const double r = settled_radius_at(w0, 2.0, variance, init, {});
        EXPECT_NEAR(r / optimum, 1.0, 0.10)
            << "N = " << n << ", sigma_v^2 = " << variance << ", from " << init << ": " << r
            << " against " << optimum;
      }
      const double unshrunk =
          settled_radius_at(w0, 2.0, variance, optimum, {.gradient_factor = 1000.0});
      EXPECT_NEAR(unshrunk / optimum, 1.0, 0.05) << "shrink off, N = " << n << ": " << unshrunk;
    }
  }
}

// Paper Fig. 4's bowl (Hessian 2 I) at its minimum w = 0, N = 2 and 5, two of its noise variances,
// with the shrink off (min_snr_fraction 1; at |g| = 0 it binds, by design): the radius
// the estimators settle on is within 10 % of snr::optimal_shell's sqrt(2 sigma_v / h), from a
// start 5x too small and one 3x too large.
TEST(SnrTuned, SettlesWithinTenPercentOfTheOptimalShellOnTheFig4Bowl) {
  for (const int n : {2, 5}) {
    for (const double variance : {0.1, 0.65}) {
      const double optimum =
          wpg::snr::optimal_shell(
              {.dim = n, .gradient_norm = 1.0, .curvature = 2.0, .noise_variance = variance})
              .parameter;
      for (const double init : {0.2 * optimum, 3.0 * optimum}) {
        // min_snr_fraction 1: the SNR target itself, without the shrink as the gradient vanishes.
        const double r = settled_radius_at(Eigen::VectorXd::Zero(n), 2.0, variance, init,
                                           {.min_snr_fraction = 1.0});
        EXPECT_NEAR(r / optimum, 1.0, 0.10)
            << "N = " << n << ", sigma_v^2 = " << variance << ", from " << init << ": " << r
            << " against " << optimum;
      }
    }
  }
}

/// The inverse cost of transport times `scale`.
struct ScaledReward {
  wpg::CostOfTransport inner;
  double scale = 1.0;
  void score(const wpg::StrokeRecord& record, wpg::RewardResult& result) {
    inner.score(record, result);
    result.value *= scale;
  }
  std::span<const std::string_view> diagnostic_names() const { return inner.diagnostic_names(); }
};

template <class Optimizer>
Eigen::VectorXd learned(Optimizer optimizer, double scale) {
  wpg::MockPlate plate({.seed = 3});
  const wpg::SymmetricStroke stroke({.amplitude_m = 0.03, .period_s = 1.0});
  wpg::Learner learner(plate, stroke, std::move(optimizer),
                       {.trials = 120, .seed = wpg::learner_seed(3), .durable = false},
                       ScaledReward{wpg::CostOfTransport::of_rig(plate.info()), scale});
  learner.run();
  return learner.optimizer().parameters();
}

// With the reward normalised, multiplying the reward by 10 or 0.1 leaves the learning the same
// (to rounding) on the noisy MockPlate, radius tuning included; without it, the fixed-eta step
// scales with the reward and the runs part.
TEST(SnrTuned, MultiplyingTheRewardChangesNothingWhenItIsNormalised) {
  const auto w0 = wpg::SymmetricStroke::square();
  const wpg::StrokeLearningParams settings;
  const Eigen::VectorXd tuned = learned(settings.snr_tuned_optimizer(w0, {}), 1.0);
  const Eigen::VectorXd fixed = learned(settings.shell_optimizer(w0), 1.0);
  for (const double scale : {10.0, 0.1}) {
    EXPECT_LT((learned(settings.snr_tuned_optimizer(w0, {}), scale) - tuned).norm(), 1e-6)
        << "x" << scale;
    EXPECT_GT((learned(settings.shell_optimizer(w0), scale) - fixed).norm(), 1e-2) << "x" << scale;
  }
}

// save()/load(): a copy restored from text mid-run continues bit for bit as the original.
TEST(SnrTuned, ItsEstimatorStateSurvivesSaveAndLoad) {
  using Tuned = wpg::SnrTunedWeightPerturbation<2>;
  Tuned a(Tuned::Inner(Eigen::Vector2d(1.0, -0.5), wpg::ShellSampler<2>(0.1),
                       {.learning_rate = 0.05}, wpg::MovingAverageBaseline(0.2)));
  Tuned b = a;
  wpg::Rng rng(11);
  std::mt19937_64 noise_rng(5);  // the measurement noise, apart from the optimiser's draws
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int t = 0; t < 60; ++t)
    ASSERT_TRUE(a.try_tell(a.ask(rng).squaredNorm() + noise(noise_rng)));
  (void)a.ask(rng);  // a pending candidate is part of the state
  std::stringstream text;
  a.save(text);
  b.load(text);
  wpg::Rng rng_b = rng;
  for (int t = 0; t < 60; ++t) {
    const double v = noise(noise_rng);
    ASSERT_TRUE(a.try_tell(a.ask(rng).squaredNorm() + v));
    ASSERT_TRUE(b.try_tell(b.ask(rng_b).squaredNorm() + v));
  }
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_EQ(a.radius(), b.radius());
  EXPECT_NE(a.learning_rate(), 0.05);  // the step adaptation's state was restored, not idle
  EXPECT_EQ(a.learning_rate(), b.learning_rate());
  std::stringstream corrupt("wpg.weight_perturbation 2\n");
  EXPECT_THROW(b.load(corrupt), wpg::FormatError);
  EXPECT_EQ(a.parameters(), b.parameters());
}

/// eta after `trials` updates of the step adaptation alone (the radius fixed at 0.1, the reward
/// normalised) on J(w) = reward(w) + v, v ~ N(0, 0.1^2), from w0 = (1, 0, 0, 0, 0).
template <class Reward>
double adapted_learning_rate(Reward reward, int trials) {
  using Tuned = wpg::SnrTunedWeightPerturbation<5>;
  Tuned tuned(Tuned::Inner(wpg::Vector<5>::Unit(0), wpg::ShellSampler<5>(0.1),
                           {.learning_rate = 0.1, .goal = wpg::Goal::maximize},
                           wpg::MovingAverageBaseline(0.2)),
              {.tune_radius = false});
  wpg::Rng rng(3);
  std::mt19937_64 noise_rng(9);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int t = 0; t < trials; ++t)
    EXPECT_TRUE(tuned.try_tell(reward(tuned.ask(rng)) + noise(noise_rng)));
  return tuned.learning_rate();
}

// Cumulative step-size adaptation (docs/learning.md, "The step length"): on a reward that only
// rises along one direction, successive updates agree (E[u] = r g / (N rms) != 0), |p|^2
// exceeds its uncorrelated length and eta grows to its bound; at the top of a bowl, successive
// steps of the AR(1) walk about the optimum are anticorrelated (lag-1 correlation -a / 2) and
// eta shrinks below where it started; with the adaptation off it stays.
TEST(SnrTuned, TheStepGrowsWhileTheUpdatesAgreeAndShrinksAtTheOptimum) {
  const auto slope = [](const wpg::Vector<5>& w) { return 3.0 * w(1); };
  const auto bowl = [](const wpg::Vector<5>& w) {
    return -(w - wpg::Vector<5>::Unit(0)).squaredNorm();
  };
  const double max = wpg::SnrTunedParams{}.max_step_factor * 0.1;
  EXPECT_NEAR(adapted_learning_rate(slope, 200), max, 1e-12);
  EXPECT_LT(adapted_learning_rate(bowl, 2000), 0.05);
}

TEST(SnrTuned, RejectsBadParameters) {
  EXPECT_THROW(wpg::SnrTunedParams{.step_path = 0.0}.validate(), wpg::InvalidArgument);
  EXPECT_THROW(wpg::SnrTunedParams{.max_step_factor = 0.5}.validate(), wpg::InvalidArgument);
  EXPECT_THROW(wpg::SnrTunedParams{.window = 2.0}.validate(), wpg::InvalidArgument);
  EXPECT_THROW(wpg::SnrTunedParams{.dither = 0.0}.validate(), wpg::InvalidArgument);
  EXPECT_NO_THROW((wpg::SnrTunedParams{.tune_radius = false, .dither = 0.0}.validate()));
  EXPECT_THROW((wpg::SnrTunedParams{.min_radius = 2.0, .max_radius = 1.0}.validate()),
               wpg::InvalidArgument);
}

using Optimizer = wpg::ShellWeightPerturbation<5>;
using Learner =
    wpg::Learner<wpg::testing::AnalyticRig, wpg::SymmetricStroke, wpg::CostOfTransport, Optimizer>;
const wpg::SymmetricStroke kStroke({.amplitude_m = 0.03, .period_s = 1.0});

Optimizer make_optimizer() {
  const auto w0 = wpg::SymmetricStroke::square();
  return Optimizer(w0, wpg::ShellSampler<5>(0.04 * w0.norm()),
                   {.learning_rate = 0.05, .goal = wpg::Goal::maximize, .fixed_norm = w0.norm()});
}

// Every third trial is followed by an evaluation of w: its own row (status evaluation, z = 0,
// the closed-form reward of w as true_reward), never told to the optimiser; a stopped and
// resumed run writes the same log and checkpoint as an uninterrupted one.
TEST(Learner, EvaluationRowsAndTheTrueRewardColumnResumeBitIdentically) {
  wpg::testing::TempDir dir;
  const wpg::LearnerParams params{.trials = 30, .eval_every = 3, .durable = false};
  const auto run = [&](const std::string& name, std::uint64_t stop_at) {
    wpg::testing::AnalyticRig rig;
    Learner learner(rig, kStroke, make_optimizer(), params);
    learner.set_truth([&rig](const auto& w) { return rig.reward_of(kStroke.waveform(w)); });
    learner.set_log(dir.path / (name + ".csv"));
    learner.set_checkpoint(dir.path / (name + ".ckpt"));
    if (fs::exists(dir.path / (name + ".ckpt")))
      learner.resume();
    learner.run([&](const wpg::TrialResult& r) { return r.trial < stop_at; });
    return learner.optimizer().updates();
  };
  EXPECT_EQ(run("whole", 30), 30u);  // the evaluations are not updates
  run("parted", 13);
  run("parted", 30);
  EXPECT_EQ(wpg::testing::read(dir.path / "parted.csv"),
            wpg::testing::read(dir.path / "whole.csv"));
  EXPECT_EQ(wpg::testing::read(dir.path / "parted.ckpt"),
            wpg::testing::read(dir.path / "whole.ckpt"));

  const auto rows = wpg::TrialLog::read(dir.path / "whole.csv");
  ASSERT_EQ(rows.size(), 40u);
  wpg::testing::AnalyticRig rig;
  int evaluations = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    EXPECT_NEAR(row.true_reward, rig.reward_of(kStroke.waveform(row.w)), 1e-12);
    if (row.status != "evaluation")
      continue;
    ++evaluations;
    EXPECT_EQ(row.trial % 3, 0u);
    EXPECT_EQ(row.trial, rows[i - 1].trial);  // after its learning trial, with its w
    EXPECT_EQ(row.w, rows[i - 1].w);
    EXPECT_EQ(row.z.norm(), 0.0);
    EXPECT_TRUE(std::isnan(row.baseline));
    EXPECT_NEAR(row.reward, row.true_reward, 0.05 * row.true_reward);  // the rig's small noise
  }
  EXPECT_EQ(evaluations, 10);
}

// Noise scale 0 is the noise-free plate; 1 is the calibrated one, bit for bit.
TEST(MockPlate, NoiseScaleZeroIsNoiseFreeAndOneIsTheDefault) {
  const wpg::SymmetricStroke stroke({.amplitude_m = 0.03, .period_s = 1.0});
  const auto waveform = stroke.waveform(wpg::SymmetricStroke::sine());
  const auto reward = [&](const wpg::MockPlateParams& params) {
    wpg::MockPlate plate(params);
    std::vector<double> setpoints;
    wpg::sample_trajectory(waveform, 1.0, plate.info(), setpoints);
    wpg::StrokeRecord record;
    EXPECT_TRUE(
        plate.run(setpoints, {.period_s = 1.0, .periods = 3, .settling_periods = 2}, record));
    return plate.truth().reward;
  };
  const wpg::MockPlateParams calibrated{.seed = 5};
  EXPECT_EQ(reward({.seed = 5, .noise_scale = 0.0}), reward(calibrated.noise_free()));
  EXPECT_EQ(reward({.seed = 5, .noise_scale = 1.0}), reward(calibrated));
  EXPECT_NE(reward({.seed = 5, .noise_scale = 2.0}), reward(calibrated));
  EXPECT_THROW((wpg::MockPlateParams{.noise_scale = 6.0}.validate()), wpg::InvalidArgument);
}

}  // namespace test_snr_tuned
