// wpg's main job, measured: learning the stroke on MockPlate with the paper's final
// configuration (StrokeLearningParams, wpg-learn's defaults) from the smoothed square.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mock_plate_optimum.hpp"
#include "support/error_message.hpp"
#include <wpg/wpg.hpp>

namespace {

using Parameters = wpg::SymmetricStroke::Parameters;

// Online one-flap learning for 400 trials, seeded as `wpg-learn --seed s` seeds it: the plate with
// s, the learner with wpg::learner_seed(s).
Parameters learn(std::uint64_t seed) {
  const auto w0 = wpg::SymmetricStroke::square();
  wpg::MockPlate plate({.seed = seed});
  wpg::Learner learner(plate, wpg::SymmetricStroke(),
                       wpg::StrokeLearningParams{}.shell_optimizer(w0),
                       {.trials = 400, .seed = wpg::learner_seed(seed)});
  EXPECT_EQ(learner.run().reason, wpg::StopReason::completed);
  return learner.optimizer().parameters();
}

double noise_free_reward(const Parameters& w) {
  const auto z = wpg::SymmetricStroke().waveform(w);
  return wpg::steady_state_truth(wpg::MockPlateParams{}.noise_free(), z, z.period()).value().reward;
}

TEST(StrokeLearning, BadSettingsAreNamedBeforeTheSamplerSeesThem) {
  using wpg::testing::expect_invalid_argument;
  const auto w0 = wpg::SymmetricStroke::square();
  expect_invalid_argument(
      [&] { (void)wpg::StrokeLearningParams{.radius_fraction = -1.0}.shell_optimizer(w0); },
      "StrokeLearningParams: radius_fraction");
  expect_invalid_argument(
      [&] {
        (void)wpg::StrokeLearningParams{.radius_fraction = std::nan("")}.gaussian_optimizer(w0);
      },
      "StrokeLearningParams: radius_fraction");
  expect_invalid_argument(
      [] { (void)wpg::StrokeLearningParams{}.shell_optimizer(wpg::Vector<5>::Zero()); },
      "StrokeLearningParams: w0 must be non-zero");
}

TEST(StrokeLearning, LearnsOnTheSphereOfW0AtAnyScale) {
  // The stroke is blind to |w|, so any finite non-zero w0 is a valid start. |w0| once overflowed
  // beyond ~1e154 (a shell of infinite radius) and vanished below ~1e-154 (w0 "zero", and every
  // update refused because w could not be normalised).
  const Parameters direction(0.2, -1.0, 0.5, 0.3, 0.8);
  const double unit_norm = std::sqrt(0.04 + 1.0 + 0.25 + 0.09 + 0.64);
  for (double scale : {1e-320, 1e-200, 1e-154, 1e154, 1e300}) {
    const Parameters w0 = scale * direction;
    // A subnormal w0 (and its shell radius) holds a few digits only.
    const double tolerance = scale < 1e-300 ? 1e-2 : 1e-14;
    auto optimizer = wpg::StrokeLearningParams{}.shell_optimizer(w0);
    EXPECT_NEAR(optimizer.params().fixed_norm / (scale * unit_norm), 1.0, tolerance) << scale;
    EXPECT_NEAR(optimizer.sampler().radius() / (0.1 * scale * unit_norm), 1.0, tolerance);
    wpg::Rng rng(7);
    for (int i = 0; i < 20; ++i) {
      const Parameters candidate = optimizer.ask(rng) / scale;
      optimizer.tell(candidate.dot(direction));  // any reward of the direction
    }
    EXPECT_EQ(optimizer.updates(), 20u) << scale;
    EXPECT_NEAR(optimizer.parameters().stableNorm() / (scale * unit_norm), 1.0, tolerance) << scale;
    EXPECT_NEAR(wpg::SymmetricStroke().waveform(optimizer.parameters()).amplitude(), 0.03, 1e-16);
  }
}

TEST(StrokeLearning, DefaultsReachNinetyFivePercentOfTheOptimumWithin400Trials) {
  const auto optimum = wpg::testing::recorded("optimum");
  int converged = 0;
  std::vector<Parameters> directions;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Parameters w = learn(seed);
    const double reward = noise_free_reward(w);
    std::printf("seed %2llu: reward %.4f (%.1f %% of the optimum)\n",
                static_cast<unsigned long long>(seed), reward, 100.0 * reward / optimum.reward);
    if (reward >= 0.95 * optimum.reward) {
      ++converged;
      directions.push_back(w.normalized());
    }
  }
  EXPECT_GE(converged, 9);
  // They all find the same stroke: the recorded optimum's direction, to within a few degrees.
  const Parameters target = optimum.w.normalized();
  for (const auto& d : directions) {
    const double angle_deg = std::acos(std::min(1.0, d.dot(target))) * 180.0 / std::numbers::pi;
    EXPECT_LT(angle_deg, 8.0) << d.transpose();
  }
}

}  // namespace
