// differentiate() and integrate_periods() against closed forms, on uniform and non-uniform grids.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "support/error_message.hpp"
#include <wpg/reward/sampled_calculus.hpp>

namespace {

using wpg::Index;
using wpg::PeriodWindow;
using wpg::testing::invalid_argument_message;

// A non-uniform grid: t_i = i h + 0.3 h sin(1.7 i), strictly increasing.
Eigen::VectorXd jittered_times(Index n, double h) {
  Eigen::VectorXd t(n);
  for (Index i = 0; i < n; ++i) {
    t(i) = static_cast<double>(i) * h + 0.3 * h * std::sin(1.7 * static_cast<double>(i));
  }
  return t;
}

TEST(Differentiate, IsExactForQuadraticsOnANonUniformGrid) {
  const Eigen::VectorXd t = jittered_times(40, 0.01);
  const auto time = [&](Index i) { return t(i); };
  const Eigen::VectorXd y = (1.0 + 2.0 * t.array() - 3.0 * t.array().square()).matrix();
  Eigen::VectorXd dydt(40);
  wpg::differentiate(time, y, dydt);
  const Eigen::VectorXd truth = (2.0 - 6.0 * t.array()).matrix();
  EXPECT_LT((dydt - truth).cwiseAbs().maxCoeff(), 1e-10);  // ends included
}

TEST(Differentiate, IsSecondOrderOnASine) {
  // Halving h divides the error by about 4, inside and at the ends.
  double previous = 0.0;
  for (Index n : {101, 201, 401}) {
    const double h = 1.0 / static_cast<double>(n - 1);
    const double omega = 2.0 * std::numbers::pi;
    Eigen::VectorXd y(n), dydt(n);
    for (Index i = 0; i < n; ++i)
      y(i) = std::sin(omega * static_cast<double>(i) * h);
    wpg::differentiate([h](Index i) { return static_cast<double>(i) * h; }, y, dydt);
    double error = 0.0;
    for (Index i = 0; i < n; ++i) {
      error =
          std::max(error, std::abs(dydt(i) - omega * std::cos(omega * static_cast<double>(i) * h)));
    }
    if (previous > 0.0) {
      EXPECT_NEAR(previous / error, 4.0, 0.3) << n;
    }
    previous = error;
  }
}

TEST(IntegratePeriods, PeriodicRuleIntegratesSinSquaredExactlyOverTfsSamples) {
  // 1000 samples of one 1 s period (the last at 0.999 s): the closing segment wraps to t = 0.
  const Index n = 1000;
  const double fs = 1000.0;
  Eigen::VectorXd y(n);
  for (Index i = 0; i < n; ++i)
    y(i) = std::pow(std::sin(2.0 * std::numbers::pi * static_cast<double>(i) / fs), 2);
  Eigen::VectorXd per(1);
  const double total = wpg::integrate_periods([fs](Index i) { return static_cast<double>(i) / fs; },
                                              y, PeriodWindow{0.0, 1.0, 1}, per);
  EXPECT_NEAR(total, 0.5, 1e-14);
  EXPECT_EQ(per(0), total);
}

TEST(IntegratePeriods, InterpolatesBoundariesBetweenSamplesOnANonUniformGrid) {
  // y = a + b t is integrated exactly by the trapezoidal rule, boundaries between samples too.
  const Eigen::VectorXd t = jittered_times(500, 0.01);  // about 0 .. 5 s
  const Eigen::VectorXd y = (0.5 + 2.0 * t.array()).matrix();
  const PeriodWindow window{.start_s = 0.123, .period_s = 1.3, .periods = 3};
  Eigen::VectorXd per(3);
  const double total = wpg::integrate_periods([&](Index i) { return t(i); }, y, window, per);
  const auto primitive = [](double s) { return 0.5 * s + s * s; };
  for (Index k = 0; k < 3; ++k) {
    const double a = 0.123 + 1.3 * static_cast<double>(k);
    EXPECT_NEAR(per(k), primitive(a + 1.3) - primitive(a), 1e-12) << k;
  }
  EXPECT_NEAR(total, primitive(window.end_s()) - primitive(0.123), 1e-12);
}

TEST(IntegratePeriods, RejectsWindowsThatDoNotFit) {
  const Index n = 100;
  const auto time = [](Index i) { return 0.01 * static_cast<double>(i); };  // 0 .. 0.99 s
  const Eigen::VectorXd y = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd per(1);
  EXPECT_EQ(invalid_argument_message([&] {
              wpg::integrate_periods(time, y, PeriodWindow{-0.5, 1.0, 1}, per);
            }),
            "integrate_periods: window.start_s must be >= the first sample time 0 (got -0.5)");
  EXPECT_EQ(invalid_argument_message([&] {
              wpg::integrate_periods(time, y, PeriodWindow{0.02, 1.0, 1}, per);
            }),
            "integrate_periods: window end must be <= the last sample time plus one sample "
            "interval = 1 (got 1.02)");
  EXPECT_EQ(invalid_argument_message([&] {
              wpg::integrate_periods(time, y, PeriodWindow{0.0, 0.4, 2}, per);
            }),
            "integrate_periods: per_period length must be equal to window.periods = 2 (got 1)");
  EXPECT_NEAR(wpg::integrate_periods(time, y, PeriodWindow{0.0, 1.0, 1}, per), 1.0, 1e-12);
}

}  // namespace
