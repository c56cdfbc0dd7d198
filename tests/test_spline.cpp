#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

// Reference values: tests/reference/spline_reference.py (scipy CubicSpline, bc_type='periodic').
// Each row is (t, S(t), S'(t), S''(t)).
// kStrokeKnots: period 1.0, knots [0.0, 0.2, 0.9, 1.0, 0.4, -0.3, 0.0, -0.2, -0.9, -1.0, -0.4, 0.3]
constexpr double kStrokeKnots[][4] = {
    {0.0, 0.0, -3.1846153846153804, 149.53846153846143},
    {0.013, -0.028968422399999954, -1.2877897846153816, 142.28086153846144},
    {0.1, 0.33446153846153853, 8.667692307692308, 56.49230769230774},
    {0.2345, 1.0410811275076925, -1.8264782769230787, -107.96012307692308},
    {0.41, -0.2822153846153847, -3.505846153846152, 242.58461538461546},
    {0.5, 0.0, 3.1846153846153795, -149.5384615384617},
    {0.61803, -0.49719550128491585, -9.232535703876916, -6.163643076923009},
    {0.777, -0.8705591487999995, 6.068532184615397, 90.09526153846163},
    {0.9, 0.23569230769230795, 5.732307692307671, -202.70769230769244},
    {0.999999, 3.1846901530907523e-06, -3.184764920564678, 149.5334370461536},
    {-0.3, -1.0376615384615384, -2.088000000000003, 118.96615384615382},
    {1.7, -1.0376615384615384, -2.088000000000003, 118.96615384615382},
};
// kIrregular: period 2.5, knots [0.3, -1.1, 0.4, 2.0, 0.0, -0.6, 0.9]
constexpr double kIrregular[][4] = {
    {0.0, 0.3, -4.71219512195122, -11.243707317073174},
    {0.0325, 0.14166914660975607, -5.008055209756098, -6.963067317073173},
    {0.25, -0.8864146341463416, -3.407121951219512, 21.684292682926838},
    {0.5862499999999999, -0.4114069753204273, 5.57166725926829, 15.703386146341458},
    {1.025, 2.0001095170731706, 1.02735278048781, -42.03999219512193},
    {1.25, 1.2140243902439027, -6.658536585365852, -13.423609756097562},
    {1.545075, -0.5317171628229603, -3.221749794283319, 23.490578200975605},
    {1.9425000000000001, 0.058141393748780995, 5.001771456585368, 2.2483972682926705},
    {2.25, 1.0011951219512196, -0.39541463414634254, -23.29053658536586},
    {2.4999975, 0.3000117804526677, -4.712167012532344, -11.243827785365848},
    {-0.75, -0.6821121951219514, 1.834887804878048, 25.860526829268302},
    {4.25, -0.6821121951219514, 1.834887804878048, 25.860526829268302},
};

template <int K, std::size_t Rows>
void expect_matches_reference(const wpg::PeriodicCubicSpline<K>& spline,
                              const double (&reference)[Rows][4]) {
  for (const auto& row : reference) {
    const double t = row[0];
    EXPECT_NEAR(spline(t), row[1], 1e-9) << "value at t = " << t;
    EXPECT_NEAR(spline.derivative(t), row[2], 1e-9) << "slope at t = " << t;
    EXPECT_NEAR(spline.second_derivative(t), row[3], 1e-7 * (1.0 + std::abs(row[3])))
        << "curvature at t = " << t;
  }
}

TEST(PeriodicCubicSpline, MatchesScipyWithFixedKnotCount) {
  wpg::Vector<12> y;
  y << 0.0, 0.2, 0.9, 1.0, 0.4, -0.3, 0.0, -0.2, -0.9, -1.0, -0.4, 0.3;
  expect_matches_reference(wpg::PeriodicCubicSpline<12>(1.0, y), kStrokeKnots);
}

TEST(PeriodicCubicSpline, MatchesScipyWithDynamicKnotCount) {
  Eigen::VectorXd y(7);
  y << 0.3, -1.1, 0.4, 2.0, 0.0, -0.6, 0.9;
  expect_matches_reference(wpg::PeriodicCubicSpline<>(2.5, y), kIrregular);
}

TEST(PeriodicCubicSpline, InterpolatesAndIsC2AtEveryKnotAndAcrossThePeriod) {
  Eigen::VectorXd y(9);
  y << 1.0, -2.0, 0.5, 0.25, 3.0, -1.0, 0.0, 2.0, -0.5;
  const double period = 1.8;
  const wpg::PeriodicCubicSpline<> spline(period, y);
  const double h = period / 9.0;
  const auto& c = spline.coefficients();
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(spline(k * h), y(k), 1e-12);
    // The end of piece k-1 (wrapping to the last piece at the period boundary) meets piece k.
    const int prev = (k + 8) % 9;
    const double s = h;
    const double value = c(prev, 0) + s * (c(prev, 1) + s * (c(prev, 2) + s * c(prev, 3)));
    const double slope = c(prev, 1) + s * (2.0 * c(prev, 2) + 3.0 * s * c(prev, 3));
    const double curvature = 2.0 * c(prev, 2) + 6.0 * s * c(prev, 3);
    EXPECT_NEAR(value, c(k, 0), 1e-11) << "C0 at knot " << k;
    EXPECT_NEAR(slope, c(k, 1), 1e-10) << "C1 at knot " << k;
    EXPECT_NEAR(curvature, 2.0 * c(k, 2), 1e-8) << "C2 at knot " << k;
  }
  for (double t : {-3.1, -0.2, 0.7, 5.9}) {
    EXPECT_NEAR(spline(t), spline(t + period), 1e-12);
    EXPECT_NEAR(spline.derivative(t), spline.derivative(t + 2 * period), 1e-10);
  }
}

TEST(PeriodicCubicSpline, ReproducesAConstantExactly) {
  const wpg::PeriodicCubicSpline<6> spline(1.0, wpg::Vector<6>::Constant(0.7));
  for (double t : {0.0, 0.1, 0.55, 0.99}) {
    EXPECT_DOUBLE_EQ(spline(t), 0.7);
    EXPECT_NEAR(spline.derivative(t), 0.0, 1e-14);
  }
}

// Exact extrema agree with a very dense sampling, and are never below it.
TEST(PeriodicCubicSpline, ExactPeaksBoundAndMatchDenseSampling) {
  Eigen::VectorXd y(12);
  y << 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, -1.0, -1.0, -1.0, -1.0, -1.0;
  const wpg::PeriodicCubicSpline<> spline(1.0, y);
  double dense = 0.0, dense_slope = 0.0, dense_curvature = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double t = i / 200000.0;
    dense = std::max(dense, std::abs(spline(t)));
    dense_slope = std::max(dense_slope, std::abs(spline.derivative(t)));
    dense_curvature = std::max(dense_curvature, std::abs(spline.second_derivative(t)));
  }
  EXPECT_GE(spline.max_abs(), dense - 1e-15);
  EXPECT_NEAR(spline.max_abs(), dense, 1e-9);
  EXPECT_GT(spline.max_abs(), 1.0);  // the smoothed square overshoots its knots
  EXPECT_GE(spline.max_abs_derivative(), dense_slope - 1e-12);
  EXPECT_NEAR(spline.max_abs_derivative(), dense_slope, 1e-6);
  // S'' is linear between knots with slope up to ~1e4 here, so the grid misses its peak by
  // up to slope * grid step / 2.
  EXPECT_GE(spline.max_abs_second_derivative(), dense_curvature - 1e-12);
  EXPECT_NEAR(spline.max_abs_second_derivative(), dense_curvature, 1e-4 * dense_curvature);
}

TEST(PeriodicCubicSpline, ExactPeakIsHomogeneousFrom1eMinus300To1e300) {
  // max_abs() of c y is |c| max_abs(y): the interior extrema (roots of S') must be found at every
  // scale. Before the roots were scaled first, q^2 - 4pr overflowed beyond ~1e153 and underflowed
  // below ~1e-200, the extremum was missed and a smaller knot value taken for the peak.
  wpg::Vector<12> y;
  y << 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, -1.0, -1.0, -1.0, -1.0, -1.0;  // the smoothed square
  const wpg::PeriodicCubicSpline<12> unit(1.0, y);
  ASSERT_GT(unit.max_abs(), 1.05);  // it overshoots its knots, so the peak is an interior one
  for (int exponent = -300; exponent <= 300; ++exponent) {
    const double c = std::pow(10.0, exponent);
    const wpg::PeriodicCubicSpline<12> scaled(1.0, c * y);
    EXPECT_NEAR(scaled.max_abs() / c, unit.max_abs(), 1e-14) << "scale " << c;
  }
}

TEST(PeriodicCubicSpline, ANonFiniteTimeGivesNaNInsteadOfAnIndex) {
  Eigen::VectorXd y(4);
  y << 0.0, 1.0, 0.0, -1.0;
  const wpg::PeriodicCubicSpline<> spline(1.0, y);
  for (double t : {std::nan(""), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    EXPECT_TRUE(std::isnan(spline(t))) << t;
    EXPECT_TRUE(std::isnan(spline.derivative(t))) << t;
    EXPECT_TRUE(std::isnan(spline.second_derivative(t))) << t;
  }
}

TEST(PeriodicCubicSpline, RejectsBadInput) {
  EXPECT_THROW(wpg::PeriodicCubicSpline<>(0.0, Eigen::VectorXd::Zero(5)), wpg::InvalidArgument);
  EXPECT_THROW(wpg::PeriodicCubicSpline<>(1.0, Eigen::VectorXd::Zero(2)), wpg::InvalidArgument);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(5);
  y(3) = std::nan("");
  try {
    wpg::PeriodicCubicSpline<> spline(1.0, y);
    FAIL() << "expected InvalidArgument";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "PeriodicCubicSpline: values[3] must be finite (got nan)");
  }
}

}  // namespace
