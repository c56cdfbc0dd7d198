#include <cmath>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

TEST(NoBaseline, IsZero) {
  wpg::NoBaseline b;
  b.observe(5.0);
  EXPECT_EQ(b.value(), 0.0);
}

TEST(ConstantBaseline, KeepsItsValue) {
  wpg::ConstantBaseline b(2.5);
  b.observe(100.0);
  EXPECT_EQ(b.value(), 2.5);
  EXPECT_THROW(wpg::ConstantBaseline(std::nan("")), wpg::InvalidArgument);
}

TEST(MovingAverageBaseline, FirstValueInitialisesThenAveragesExponentially) {
  wpg::MovingAverageBaseline b(0.25);
  EXPECT_FALSE(b.value().has_value());
  b.observe(4.0);
  EXPECT_EQ(b.value(), 4.0);
  b.observe(8.0);
  EXPECT_DOUBLE_EQ(*b.value(), 0.25 * 8.0 + 0.75 * 4.0);
  // Closed form of the recursion for a constant input c after the first value j0:
  // b_n = c + (j0 - c)(1 - gamma)^n.
  for (int i = 0; i < 20; ++i)
    b.observe(1.0);
  EXPECT_NEAR(*b.value(), 1.0 + (5.0 - 1.0) * std::pow(0.75, 20), 1e-12);
}

TEST(MovingAverageBaseline, RejectsGammaOutsideUnitInterval) {
  for (double gamma : {0.0, -0.1, 1.5, std::nan("")}) {
    EXPECT_THROW(wpg::MovingAverageBaseline{gamma}, wpg::InvalidArgument) << gamma;
  }
  try {
    wpg::MovingAverageBaseline b(2.0);
    FAIL() << "expected InvalidArgument";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "MovingAverageBaseline: gamma must be in (0, 1] (got 2)");
  }
}

TEST(Baselines, StateRoundTripsExactly) {
  wpg::MovingAverageBaseline a(0.1);
  a.observe(1.0 / 3.0);
  a.observe(std::sqrt(2.0));
  std::stringstream text;
  a.save(text);
  wpg::MovingAverageBaseline b(0.1);
  b.load(text);
  EXPECT_EQ(a.value(), b.value());  // bit-identical

  wpg::EvaluatedBaseline e;
  std::stringstream empty;
  e.save(empty);
  e.observe_center(7.0);
  e.load(empty);
  EXPECT_FALSE(e.value().has_value());

  std::istringstream corrupt("moving_average_baseline.b 1 banana");
  EXPECT_THROW(b.load(corrupt), wpg::FormatError);
  std::istringstream wrong("constant_baseline.b 3");
  EXPECT_THROW(b.load(wrong), wpg::FormatError);
}

}  // namespace
