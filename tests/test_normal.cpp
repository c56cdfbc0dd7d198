// The ziggurat standard normal of wpg/core/random.hpp: its tables, moments, tails and
// distribution against the exact normal, and its statelessness.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

TEST(NormalZiggurat, LayersHaveEqualArea) {
  const auto& t = wpg::detail::normal_ziggurat();
  const double r = wpg::detail::NormalZiggurat::kR;
  const double v = r * std::exp(-0.5 * r * r) +
                   std::sqrt(0.5 * std::numbers::pi) * std::erfc(r / std::numbers::sqrt2);
  for (std::size_t i = 1; i < 256; ++i) {
    const double x = t.w[i] * 0x1.0p52;
    EXPECT_NEAR(x * (t.f[i - 1] - t.f[i]), v, 1e-9 * v) << "layer " << i;
    EXPECT_NEAR(t.f[i], std::exp(-0.5 * x * x), 1e-15);
  }
  EXPECT_DOUBLE_EQ(t.w[255] * 0x1.0p52, r);
}

// Moments of n draws within 5 standard errors of the normal's: E x = 0, E x^2 = 1, E x^3 = 0,
// E x^4 = 3 (standard errors from Var x^k = E x^2k - (E x^k)^2: 1, 2, 15, 96).
template <class G>
void expect_normal_moments(G rng, int n) {
  double m[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const double x = wpg::detail::standard_normal(rng);
    double p = 1.0;
    for (int k = 1; k <= 4; ++k) {
      p *= x;
      m[k] += p / n;
    }
  }
  const double sn = std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(m[1], 0.0, 5.0 * 1.0 / sn);
  EXPECT_NEAR(m[2], 1.0, 5.0 * std::sqrt(2.0) / sn);
  EXPECT_NEAR(m[3], 0.0, 5.0 * std::sqrt(15.0) / sn);
  EXPECT_NEAR(m[4], 3.0, 5.0 * std::sqrt(96.0) / sn);
}

TEST(StandardNormal, MomentsForEveryKindOfEngine) {
  expect_normal_moments(wpg::Rng(1), 1000000);
  expect_normal_moments(std::mt19937(2), 200000);      // 32-bit engine: two draws per value
  expect_normal_moments(std::minstd_rand(3), 200000);  // other range: uniform_int_distribution
}

TEST(StandardNormal, TailsAndBinnedDistributionMatchTheExactNormal) {
  wpg::Rng rng(4);
  constexpr int kN = 2000000;
  // Bins: edges -4 ... 4 in steps of 0.25 plus the two outer tails; includes the ziggurat's tail
  // region beyond r = 3.654 and the wedge regions of every layer.
  std::vector<double> edges;
  for (int i = -16; i <= 16; ++i)
    edges.push_back(0.25 * i);
  std::vector<int> counts(edges.size() + 1, 0);
  int beyond_r = 0;
  int beyond_4_5 = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = wpg::detail::standard_normal(rng);
    std::size_t b = 0;
    while (b < edges.size() && x >= edges[b])
      ++b;
    ++counts[b];
    beyond_r += std::abs(x) > wpg::detail::NormalZiggurat::kR;
    beyond_4_5 += std::abs(x) > 4.5;
  }
  double chi2 = 0.0;
  for (std::size_t b = 0; b < counts.size(); ++b) {
    const double lo = b == 0 ? -INFINITY : edges[b - 1];
    const double hi = b == edges.size() ? INFINITY : edges[b];
    const double expected = kN * (normal_cdf(hi) - normal_cdf(lo));
    chi2 += (counts[b] - expected) * (counts[b] - expected) / expected;
  }
  // 33 degrees of freedom: the 99.99 % quantile is about 70.
  EXPECT_LT(chi2, 70.0);
  auto expect_tail = [&](int count, double x) {
    const double p = std::erfc(x / std::numbers::sqrt2);
    const double mean = kN * p;
    EXPECT_NEAR(count, mean, 5.0 * std::sqrt(mean)) << "P(|x| > " << x << ")";
  };
  expect_tail(beyond_r, wpg::detail::NormalZiggurat::kR);
  expect_tail(beyond_4_5, 4.5);
}

TEST(StandardNormal, IsStatelessAndFillUsesIt) {
  wpg::Rng a(5);
  wpg::Rng b = a;
  wpg::Vector<7> filled;
  wpg::detail::fill_standard_normal(a, filled);
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(filled(i), wpg::detail::standard_normal(b));
  EXPECT_EQ(a, b);  // the generator's state alone determines the next draw
}

}  // namespace
