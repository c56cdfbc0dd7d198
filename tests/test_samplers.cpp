#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

constexpr int kDraws = 100000;

// Sample moments of a sampler's draws: mean vector and second-moment matrix.
template <class S, class G>
void moments(S& sampler, G& rng, Eigen::VectorXd& mean, Eigen::MatrixXd& second) {
  const auto n = sampler.dim();
  mean.setZero(n);
  second.setZero(n, n);
  wpg::Vector<S::Dim> z;
  for (int i = 0; i < kDraws; ++i) {
    sampler.draw(rng, z);
    mean += z;
    second += z * z.transpose();
  }
  mean /= kDraws;
  second /= kDraws;
}

TEST(GaussianSampler, MomentsMatchNormalDistribution) {
  const double sigma = 0.3;
  wpg::GaussianSampler<4> sampler(sigma);
  wpg::Rng rng(1);
  Eigen::VectorXd mean;
  Eigen::MatrixXd second;
  moments(sampler, rng, mean, second);
  const double se_mean = sigma / std::sqrt(kDraws);
  const double var = sigma * sigma;
  // Var(z_i^2) = 2 sigma^4, Var(z_i z_j) = sigma^4.
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(mean(i), 0.0, 5 * se_mean);
    EXPECT_NEAR(second(i, i), var, 5 * std::sqrt(2.0) * var / std::sqrt(kDraws));
    for (int j = 0; j < i; ++j)
      EXPECT_NEAR(second(i, j), 0.0, 5 * var / std::sqrt(kDraws));
  }
  EXPECT_DOUBLE_EQ(sampler.component_variance(), var);
  EXPECT_DOUBLE_EQ(sampler.rms_magnitude(), sigma * 2.0);
}

TEST(GaussianSampler, FourthMomentAndTailAreGaussian) {
  wpg::GaussianSampler<> sampler(1, 1.0);
  wpg::Rng rng(2);
  double m4 = 0.0;
  int beyond2 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = sampler(rng)(0);
    m4 += x * x * x * x;
    beyond2 += std::abs(x) > 2.0;
  }
  m4 /= kDraws;
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / kDraws));  // Var(x^4) = 105 - 9
  const double p = std::erfc(2.0 / std::sqrt(2.0));    // P(|x| > 2) = 0.0455
  EXPECT_NEAR(beyond2 / double(kDraws), p, 5 * std::sqrt(p * (1 - p) / kDraws));
}

TEST(GaussianSampler, WorksWithAnyUniformRandomBitGenerator) {
  wpg::GaussianSampler<> sampler(3, 2.0);
  std::mt19937 mt(3);
  std::minstd_rand lcg(4);
  Eigen::VectorXd mean;
  Eigen::MatrixXd second;
  moments(sampler, mt, mean, second);
  EXPECT_NEAR(second.trace() / 3.0, 4.0, 5 * std::sqrt(2.0) * 4.0 / std::sqrt(3.0 * kDraws));
  moments(sampler, lcg, mean, second);
  EXPECT_NEAR(second.trace() / 3.0, 4.0, 5 * std::sqrt(2.0) * 4.0 / std::sqrt(3.0 * kDraws));
}

TEST(ShellSampler, NormIsExactlyTheRadius) {
  for (double r : {1e-3, 0.04, 1.0, 250.0}) {
    wpg::ShellSampler<5> fixed(r);
    wpg::ShellSampler<> dynamic(17, r);
    wpg::Rng rng(5);
    for (int i = 0; i < 1000; ++i) {
      EXPECT_NEAR(fixed(rng).norm(), r, 1e-12 * r);
      EXPECT_NEAR(dynamic(rng).norm(), r, 1e-12 * r);
    }
  }
}

TEST(ShellSampler, MeanIsZeroAndSecondMomentIsIsotropic) {
  const double r = 0.7;
  const int n = 3;
  wpg::ShellSampler<n> sampler(r);
  wpg::Rng rng(6);
  Eigen::VectorXd mean;
  Eigen::MatrixXd second;
  moments(sampler, rng, mean, second);
  const double var = r * r / n;
  // For u uniform on S^(N-1): Var(u_i) = 1/N, Var(u_i^2) = 2(N-1)/(N^2(N+2)),
  // Var(u_i u_j) = 1/(N(N+2)).
  const double sd_diag = r * r * std::sqrt(2.0 * (n - 1) / (n * n * (n + 2.0)) / kDraws);
  const double sd_off = r * r * std::sqrt(1.0 / (n * (n + 2.0)) / kDraws);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(mean(i), 0.0, 5 * std::sqrt(var / kDraws));
    EXPECT_NEAR(second(i, i), var, 5 * sd_diag);
    for (int j = 0; j < i; ++j)
      EXPECT_NEAR(second(i, j), 0.0, 5 * sd_off);
  }
  EXPECT_DOUBLE_EQ(sampler.component_variance(), var);
}

// Archimedes: on S^2 each coordinate of a uniform direction is uniform on [-1, 1]. A
// Kolmogorov-Smirnov test of u_z against that law; 1.95 / sqrt(n) is the 0.1 % critical value.
TEST(ShellSampler, DirectionIsUniformOnTheSphere) {
  wpg::ShellSampler<3> sampler(2.0);
  wpg::Rng rng(7);
  std::vector<double> u(20000);
  for (auto& x : u)
    x = sampler(rng)(2) / 2.0;
  std::sort(u.begin(), u.end());
  const double m = static_cast<double>(u.size());
  double ks = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double cdf = (u[i] + 1.0) / 2.0;
    ks = std::max({ks, std::abs(cdf - double(i) / m), std::abs(cdf - double(i + 1) / m)});
  }
  EXPECT_LT(ks, 1.95 / std::sqrt(m));
  // In 2-D the angle is uniform: chi-square over 16 sectors, 0.1 % critical value 37.7 (15 dof).
  wpg::ShellSampler<2> circle(1.0);
  int counts[16] = {};
  const int n = 32000;
  for (int i = 0; i < n; ++i) {
    const auto z = circle(rng);
    const double angle = std::atan2(z(1), z(0)) + std::numbers::pi;
    ++counts[std::min(15, int(angle / (2 * std::numbers::pi) * 16))];
  }
  double chi2 = 0.0;
  for (int c : counts)
    chi2 += (c - n / 16.0) * (c - n / 16.0) / (n / 16.0);
  EXPECT_LT(chi2, 37.7);
}

TEST(Antithetic, PairsSumToZeroAndResumeMidPair) {
  wpg::Antithetic<wpg::GaussianSampler<5>> sampler(wpg::GaussianSampler<5>(1.0));
  wpg::Rng rng(8);
  for (int i = 0; i < 100; ++i) {
    const wpg::Vector<5> a = sampler(rng);
    const wpg::Vector<5> b = sampler(rng);
    EXPECT_EQ((a + b).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(a.norm(), 0.0);
  }
  (void)sampler(rng);  // mid-pair
  std::stringstream state;
  sampler.save(state);
  const wpg::Vector<5> expected = sampler(rng);
  wpg::Antithetic<wpg::GaussianSampler<5>> restored(wpg::GaussianSampler<5>(1.0));
  restored.load(state);
  EXPECT_TRUE(restored.mirror_pending());
  EXPECT_EQ(restored(rng), expected);  // the same mirror, without touching the generator
  EXPECT_DOUBLE_EQ(sampler.component_variance(), 1.0);
}

TEST(Samplers, SameSeedSameDraws) {
  wpg::ShellSampler<> sampler(6, 0.5);
  wpg::Rng a(9), b(9);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(sampler(a), sampler(b));
}

TEST(Samplers, RejectBadParameters) {
  try {
    wpg::ShellSampler<5> s(-1.0);
    FAIL() << "expected InvalidArgument";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "ShellSampler: radius must be finite and > 0 (got -1)");
  }
  EXPECT_THROW(wpg::ShellSampler<5>(std::nan("")), wpg::InvalidArgument);
  EXPECT_THROW(wpg::GaussianSampler<5>(0.0), wpg::InvalidArgument);
  EXPECT_THROW(wpg::GaussianSampler<5>(std::numeric_limits<double>::infinity()),
               wpg::InvalidArgument);
  EXPECT_THROW(wpg::GaussianSampler<>(0, 1.0), wpg::InvalidArgument);
  try {
    wpg::GaussianSampler<5> s(4, 1.0);
    FAIL() << "expected InvalidArgument";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "GaussianSampler: dim must be equal to N (got 4)");
  }
}

}  // namespace
