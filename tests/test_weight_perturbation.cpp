#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "support/error_message.hpp"
#include <wpg/wpg.hpp>

namespace {

constexpr int kN = 5;
using V = wpg::Vector<kN>;

// J(w) = 1/2 (w - c)^T H (w - c), gradient H (w - c).
struct Quadratic {
  V center = V(0.5, -1.0, 0.25, 2.0, -0.75);
  V hessian_diag = V(1.0, 2.0, 0.5, 3.0, 1.5);
  double operator()(const V& w) const {
    return 0.5 * (w - center).cwiseProduct(hessian_diag).dot(w - center);
  }
  V gradient(const V& w) const { return hessian_diag.cwiseProduct(w - center); }
};

// The mean of many one-step updates from the same w equals sign * eta * E[z z^T] grad J =
// sign * eta * component_variance * grad J (paper eq. (4)), within 5 standard errors per
// component. The quadratic term's contribution z (z^T H z) / 2 is odd in z and averages out.
template <class Sampler, class Baseline>
void expect_mean_update(Sampler sampler, Baseline baseline, wpg::Goal goal, std::uint64_t seed) {
  const Quadratic cost;
  const V w0(1.0, 0.0, -1.0, 1.5, 0.5);
  const double eta = 0.05;
  const wpg::WeightPerturbation<Sampler, Baseline> start(
      w0, sampler, {.learning_rate = eta, .goal = goal}, baseline);
  wpg::Rng rng(seed);
  constexpr int kSamples = 200000;
  V sum = V::Zero(), sum2 = V::Zero();
  for (int i = 0; i < kSamples; ++i) {
    auto wp = start;
    wp.tell(cost(wp.ask(rng)));
    const V dw = wp.parameters() - w0;
    sum += dw;
    sum2 += dw.cwiseAbs2();
  }
  const V mean = sum / kSamples;
  const V se = ((sum2 / kSamples - mean.cwiseAbs2()) / kSamples).cwiseSqrt();
  const double sign = goal == wpg::Goal::minimize ? -1.0 : 1.0;
  const V expected = sign * eta * sampler.component_variance() * cost.gradient(w0);
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(mean(i), expected(i), 5.0 * se(i)) << "component " << i;
  }
  // The test has power: the expected update is many standard errors from zero.
  EXPECT_GT(expected.norm(), 20.0 * se.norm());
}

TEST(WeightPerturbation, MeanUpdateIsScaledGradientForGaussian) {
  const Quadratic cost;
  const double j0 = cost(V(1.0, 0.0, -1.0, 1.5, 0.5));
  expect_mean_update(wpg::GaussianSampler<kN>(0.1), wpg::ConstantBaseline(j0), wpg::Goal::minimize,
                     1);
  expect_mean_update(wpg::GaussianSampler<kN>(0.1), wpg::ConstantBaseline(j0), wpg::Goal::maximize,
                     2);
}

TEST(WeightPerturbation, MeanUpdateIsScaledGradientForShell) {
  const Quadratic cost;
  const double j0 = cost(V(1.0, 0.0, -1.0, 1.5, 0.5));
  expect_mean_update(wpg::ShellSampler<kN>(0.2), wpg::ConstantBaseline(j0), wpg::Goal::minimize, 3);
}

// Paper eq. (2) (b = J(w), two evaluations per update) and the moving-average baseline both
// take a 5-D bowl from J(w0) = 33 to within 1e-4 of that.
template <class Baseline>
void expect_convergence(double eta, std::uint64_t seed) {
  const Quadratic cost;
  const V w0 = V::Constant(3.0);
  wpg::WeightPerturbation<wpg::ShellSampler<kN>, Baseline> wp(w0, wpg::ShellSampler<kN>(0.1),
                                                              {.learning_rate = eta});
  wpg::Rng rng(seed);
  for (int i = 0; i < 10000; ++i)
    wp.tell(cost(wp.ask(rng)));
  EXPECT_LT(cost(wp.parameters()), 1e-4 * cost(w0));
  EXPECT_LT((wp.parameters() - cost.center).norm(), 0.05);
  EXPECT_EQ(wp.trials(), 10000u);
  EXPECT_EQ(wp.updates(), Baseline::evaluates_center ? 5000u : 10000u);
}

TEST(WeightPerturbation, ConvergesOnAQuadraticBowlInFiveDimensions) {
  expect_convergence<wpg::EvaluatedBaseline>(1.0, 4);
  expect_convergence<wpg::MovingAverageBaseline>(0.5, 4);
}

TEST(WeightPerturbation, MaximisesARewardWithDynamicDimension) {
  const Eigen::VectorXd peak = Eigen::VectorXd::LinSpaced(8, -1.0, 1.0);
  auto reward = [&](const Eigen::VectorXd& w) { return -(w - peak).squaredNorm(); };
  wpg::GaussianWeightPerturbation<> wp(Eigen::VectorXd::Zero(8), wpg::GaussianSampler<>(8, 0.02),
                                       {.learning_rate = 5.0, .goal = wpg::Goal::maximize});
  wpg::Rng rng(5);
  const double start = reward(wp.parameters());
  for (int i = 0; i < 6000; ++i)
    wp.tell(reward(wp.ask(rng)));
  EXPECT_GT(reward(wp.parameters()), 1e-3 * start);  // start < 0: within 0.1 % of the optimum
}

TEST(WeightPerturbation, EvaluatedBaselineAsksForWThenWPlusZ) {
  const Quadratic cost;
  const V w0 = V::Constant(1.0);
  wpg::WeightPerturbation<wpg::ShellSampler<kN>, wpg::EvaluatedBaseline> wp(
      w0, wpg::ShellSampler<kN>(0.1), {.learning_rate = 0.3});
  wpg::Rng rng(6);
  for (int round = 0; round < 3; ++round) {
    const V w = wp.parameters();
    EXPECT_EQ(wp.ask(rng), w);  // first the centre
    EXPECT_EQ(wp.pending(), decltype(wp)::Pending::center);
    const double jw = cost(w);
    wp.tell(jw);
    EXPECT_EQ(wp.parameters(), w);  // no update yet
    const V candidate = wp.ask(rng);
    const V z = candidate - w;
    EXPECT_NEAR(z.norm(), 0.1, 1e-12);
    const double jz = cost(candidate);
    wp.tell(jz);
    // Exactly paper eq. (2): dw = -eta (J(w+z) - J(w)) z.
    const V expected = w - 0.3 * (jz - jw) * wp.perturbation();
    EXPECT_EQ(wp.parameters(), expected);
    EXPECT_EQ(wp.last_baseline(), jw);
  }
  EXPECT_EQ(wp.trials(), 6u);
  EXPECT_EQ(wp.updates(), 3u);
}

TEST(WeightPerturbation, AskIsIdempotentUntilTell) {
  wpg::ShellWeightPerturbation<kN> wp(V::Zero(), wpg::ShellSampler<kN>(1.0));
  wpg::Rng rng(7);
  const V first = wp.ask(rng);
  const wpg::Rng after_first = rng;
  EXPECT_EQ(wp.ask(rng), first);
  EXPECT_EQ(rng, after_first);  // no draw on the repeated ask
}

TEST(WeightPerturbation, DiscardDropsThePendingCandidateOnly) {
  wpg::WeightPerturbation<wpg::ShellSampler<kN>, wpg::EvaluatedBaseline> wp(
      V::Constant(1.0), wpg::ShellSampler<kN>(0.1));
  wpg::Rng rng(12);
  EXPECT_EQ(wp.ask(rng), wp.parameters());
  wp.discard();  // the measurement of w failed: it is asked for again
  EXPECT_EQ(wp.ask(rng), wp.parameters());
  wp.tell(1.0);
  const V first = wp.ask(rng);
  wp.discard();  // the perturbed trial failed: a fresh z, the same centre value
  const V second = wp.ask(rng);
  EXPECT_NE(first, second);
  EXPECT_EQ(wp.updates(), 0u);
  EXPECT_EQ(wp.trials(), 1u);
  wp.tell(2.0);
  EXPECT_EQ(wp.last_baseline(), 1.0);
  EXPECT_EQ(wp.updates(), 1u);
}

TEST(WeightPerturbation, StepCapAndBoxBoundsAreEnforced) {
  const Quadratic cost;
  const V lower = V::Constant(-0.5), upper = V::Constant(0.4);
  wpg::GaussianWeightPerturbation<kN> wp(
      V::Zero(), wpg::GaussianSampler<kN>(0.05),
      {.learning_rate = 50.0, .max_step_norm = 0.05, .lower_bound = lower, .upper_bound = upper});
  wpg::Rng rng(8);
  int capped = 0;
  for (int i = 0; i < 2000; ++i) {
    wp.tell(cost(wp.ask(rng)));
    ASSERT_LE(wp.last_step().norm(), 0.05 * (1 + 1e-12));
    capped += wp.last_step().norm() > 0.05 * (1 - 1e-12);
    ASSERT_TRUE((wp.parameters().array() >= lower.array()).all());
    ASSERT_TRUE((wp.parameters().array() <= upper.array()).all());
  }
  // The optimum's 4th coordinate (2.0) lies beyond the upper bound: WP ends on the bound.
  EXPECT_NEAR(wp.parameters()(3), 0.4, 1e-12);
  EXPECT_GT(capped, 0);  // the cap was exercised
}

std::string saved(const auto& wp) {
  std::ostringstream os;
  wp.save(os);
  return os.str();
}

TEST(WeightPerturbation, SavedStateResumesBitIdentically) {
  const Quadratic cost;
  using WP = wpg::WeightPerturbation<wpg::Antithetic<wpg::ShellSampler<kN>>>;
  const auto make = [] {
    return WP(V::Constant(2.0), wpg::Antithetic(wpg::ShellSampler<kN>(0.1)), {.learning_rate = 0.7},
              wpg::MovingAverageBaseline(0.3));
  };
  WP reference = make();
  wpg::Rng rng(9);
  for (int i = 0; i < 37; ++i)
    reference.tell(cost(reference.ask(rng)));
  (void)reference.ask(rng);  // stop with a candidate pending, mid antithetic pair
  std::stringstream checkpoint;
  checkpoint << rng << '\n';
  reference.save(checkpoint);

  WP resumed = make();
  wpg::Rng resumed_rng;
  checkpoint >> resumed_rng;
  resumed.load(checkpoint);
  EXPECT_EQ(saved(resumed), saved(reference));
  for (int i = 0; i < 50; ++i) {
    reference.tell(cost(reference.ask(rng)));
    resumed.tell(cost(resumed.ask(resumed_rng)));
  }
  EXPECT_EQ(resumed.parameters(), reference.parameters());  // every bit
  EXPECT_EQ(saved(resumed), saved(reference));
}

TEST(WeightPerturbation, CorruptStateIsRejectedAndLeavesTheObjectUnchanged) {
  wpg::ShellWeightPerturbation<kN> wp(V::Constant(1.0), wpg::ShellSampler<kN>(0.1));
  wpg::Rng rng(10);
  wp.tell(1.0 * wp.ask(rng).sum());
  const std::string before = saved(wp);
  std::string text = before;
  text.replace(text.find("trials"), 6, "trails");
  std::istringstream corrupt(text);
  EXPECT_THROW(wp.load(corrupt), wpg::FormatError);
  EXPECT_EQ(saved(wp), before);
  wpg::ShellWeightPerturbation<3> other(wpg::Vector<3>::Ones(), wpg::ShellSampler<3>(0.1));
  std::istringstream mismatched(before);
  EXPECT_THROW(other.load(mismatched), wpg::FormatError);
}

TEST(WeightPerturbation, NonFiniteValueIsRejectedAndStateStaysUnchanged) {
  wpg::ShellWeightPerturbation<kN> wp(V::Constant(1.0), wpg::ShellSampler<kN>(0.1));
  wpg::Rng rng(11);
  EXPECT_THROW(wp.tell(3.0), wpg::LogicError);  // nothing asked yet
  wp.tell(wp.ask(rng).sum());
  const V candidate = wp.ask(rng);
  const std::string before = saved(wp);
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    try {
      wp.tell(bad);
      FAIL() << "expected InvalidArgument for " << bad;
    } catch (const wpg::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("value must be finite"), std::string::npos);
    }
    EXPECT_EQ(saved(wp), before);
  }
  EXPECT_EQ(wp.ask(rng), candidate);  // still pending: the trial can be re-evaluated
  wp.tell(1.0);
  EXPECT_EQ(wp.updates(), 2u);
}

// The state text with the line of field `key` replaced by `line`.
std::string with_line(const std::string& text, const std::string& key, const std::string& line) {
  const auto start = text.find("\n" + key + " ") + 1;
  const auto end = text.find('\n', start);
  return text.substr(0, start) + line + text.substr(end);
}

TEST(WeightPerturbation, LoadRejectsAStateThatIsWellFormedButImpossible) {
  using Bounded = wpg::ShellWeightPerturbation<kN>;
  Bounded wp(V::Constant(1.0), wpg::ShellSampler<kN>(0.1), {.upper_bound = V::Constant(2.0)});
  wpg::Rng rng(12);
  wp.tell(wp.ask(rng).sum());
  (void)wp.ask(rng);
  const std::string good = saved(wp);
  const std::string impossible[] = {
      // the moving average never asks for J(w), so it cannot be waiting for it or have it done
      with_line(good, "pending", "pending 1"),
      with_line(good, "center_done", "center_done 1"),
      with_line(good, "last_step", "last_step 5 0 nan 0 0 0"),
      with_line(good, "last_baseline", "last_baseline inf"),
      with_line(good, "w", "w 5 1 1 3 1 1"),  // beyond upper_bound = 2
  };
  for (const std::string& text : impossible) {
    std::istringstream is(text);
    EXPECT_THROW(wp.load(is), wpg::FormatError) << text;
    EXPECT_EQ(saved(wp), good);
  }
  std::istringstream is(good);
  EXPECT_NO_THROW(wp.load(is));

  using Mirrored = wpg::WeightPerturbation<wpg::Antithetic<wpg::ShellSampler<kN>>>;
  Mirrored pairs(V::Constant(1.0), wpg::Antithetic(wpg::ShellSampler<kN>(0.1)));
  (void)pairs.ask(rng);
  std::istringstream nan_mirror(
      with_line(saved(pairs), "antithetic.last", "antithetic.last 5 0 0 nan 0 0"));
  EXPECT_THROW(pairs.load(nan_mirror), wpg::FormatError);
}

TEST(WeightPerturbation, AStoredSizeThatIsNotTheObjectsIsRefusedBeforeAnythingIsAllocated) {
  // A dynamic-dimension state once resized its vectors to whatever the text claimed (up to 2^24
  // entries, 128 MB each) before finding the entries missing: 43 bytes of text took 18 s in the
  // fuzzer. The stored size must now be the object's own.
  using Dynamic = wpg::GaussianWeightPerturbation<wpg::Dynamic>;
  Dynamic wp(Eigen::Vector3d(1.0, 2.0, 3.0), wpg::GaussianSampler<>(3, 0.1));
  const std::string good = saved(wp);
  using Mirrored = wpg::WeightPerturbation<wpg::Antithetic<wpg::GaussianSampler<>>>;
  Mirrored pairs(Eigen::Vector3d(1.0, 2.0, 3.0), wpg::Antithetic(wpg::GaussianSampler<>(3, 0.1)));
  const std::string good_pairs = saved(pairs);
  for (const char* claim : {"16777216", "4"}) {
    std::istringstream huge(with_line(good, "z", std::string("z ") + claim + " 0 0 0"));
    try {
      wp.load(huge);
      ADD_FAILURE() << "a state of " << claim << " entries was loaded";
    } catch (const wpg::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("'z' has " + std::string(claim) +
                                           " entries but this object has dimension 3"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(saved(wp), good);
    std::istringstream mirror(
        with_line(good_pairs, "antithetic.last", std::string("antithetic.last ") + claim));
    EXPECT_THROW(pairs.load(mirror), wpg::FormatError);
    EXPECT_EQ(saved(pairs), good_pairs);
  }
}

TEST(WeightPerturbation, AHugeFiniteValueStillGivesAFiniteUpdate) {
  // With J - b = 1e308 the squared norms overflow, but the cap and the normalisation must hold.
  wpg::Rng rng(13);
  const auto huge_update = [&](wpg::WeightPerturbationParams<kN> params) {
    wpg::ShellWeightPerturbation<kN> wp(V::Constant(1.0), wpg::ShellSampler<kN>(0.1), params);
    wp.tell(wp.ask(rng).sum());  // the moving-average baseline is now about 5
    (void)wp.ask(rng);
    wp.tell(1e308);
    return wp;
  };
  const auto capped = huge_update({.max_step_norm = 1.0});
  EXPECT_NEAR(capped.last_step().norm(), 1.0, 1e-12);
  EXPECT_TRUE(capped.parameters().allFinite());
  EXPECT_LT(capped.last_step().dot(capped.perturbation()), 0.0);  // minimising: along -z

  const auto sphere = huge_update({.fixed_norm = 1.0});
  EXPECT_TRUE(sphere.parameters().allFinite());
  EXPECT_NEAR(sphere.parameters().norm(), 1.0, 1e-12);
  // w is swamped by the step, so it ends on the sphere along -z
  EXPECT_NEAR(sphere.parameters().dot(-sphere.perturbation().normalized()), 1.0, 1e-9);
}

TEST(WeightPerturbation, AnUpdateThatWouldOverflowIsRejectedAndChangesNothing) {
  wpg::ShellWeightPerturbation<kN> wp(V::Constant(1.0), wpg::ShellSampler<kN>(0.1),
                                      {.learning_rate = 1e300});
  wpg::Rng rng(14);
  wp.tell(wp.ask(rng).sum());  // sets the moving-average baseline near 5
  const V candidate = wp.ask(rng);
  const std::string before = saved(wp);
  const std::string message = wpg::testing::invalid_argument_message([&] { wp.tell(1e300); });
  EXPECT_NE(message.find("not finite with learning_rate 1e+300"), std::string::npos) << message;
  EXPECT_NE(message.find("still pending"), std::string::npos) << message;
  EXPECT_EQ(saved(wp), before);
  EXPECT_EQ(wp.ask(rng), candidate);
}

TEST(WeightPerturbation, RejectsBadParameters) {
  const auto make = [](wpg::WeightPerturbationParams<kN> p) {
    return wpg::ShellWeightPerturbation<kN>(V::Constant(1.0), wpg::ShellSampler<kN>(0.1), p);
  };
  const auto message = [&](wpg::WeightPerturbationParams<kN> p) -> std::string {
    try {
      make(p);
    } catch (const wpg::InvalidArgument& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({.learning_rate = -1.0}),
            "WeightPerturbationParams: learning_rate must be finite and > 0 (got -1)");
  EXPECT_EQ(message({.learning_rate = std::numeric_limits<double>::quiet_NaN()}),
            "WeightPerturbationParams: learning_rate must be finite and > 0 (got nan)");
  EXPECT_EQ(message({.max_step_norm = 0.0}),
            "WeightPerturbationParams: max_step_norm must be > 0 (or infinity) (got 0)");
  EXPECT_EQ(message({.fixed_norm = -2.0}),
            "WeightPerturbationParams: fixed_norm must be finite and >= 0 (got -2)");
  EXPECT_EQ(message({.lower_bound = V::Constant(1.0), .upper_bound = V::Constant(0.0)}),
            "WeightPerturbationParams: lower_bound[0] must be <= upper_bound[0] = 0 (got 1)");
  EXPECT_EQ(message({.lower_bound = V::Constant(2.0)}),
            "WeightPerturbation: w0[0] must be within the bounds (got 1)");
  EXPECT_THROW(
      wpg::ShellWeightPerturbation<>(Eigen::VectorXd::Ones(4), wpg::ShellSampler<>(5, 0.1)),
      wpg::InvalidArgument);
  EXPECT_THROW(
      wpg::ShellWeightPerturbation<kN>(V(1, 2, std::nan(""), 4, 5), wpg::ShellSampler<kN>(0.1)),
      wpg::InvalidArgument);
  EXPECT_THROW(
      wpg::ShellWeightPerturbation<kN>(V::Zero(), wpg::ShellSampler<kN>(0.1), {.fixed_norm = 1.0}),
      wpg::InvalidArgument);
}

}  // namespace
