// wpg's main job, measured: learning the stroke on MockPlate with the paper's final
// configuration (StrokeLearningParams, wpg-learn's defaults) from the smoothed square.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mock_plate_optimum.hpp"
#include "support/invalid_argument.hpp"
#include <wpg/wpg.hpp>

namespace {

using Parameters = wpg::SymmetricStroke::Parameters;

// Online one-flap learning for 400 trials with seed s (learner and plate), as `wpg-learn --seed s`.
Parameters learn(std::uint64_t seed) {
  const auto w0 = wpg::SymmetricStroke::square();
  wpg::MockPlate plate({.seed = seed});
  wpg::Learner learner(plate, wpg::SymmetricStroke(),
                       wpg::StrokeLearningParams{}.shell_optimizer(w0),
                       {.trials = 400, .seed = seed});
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
