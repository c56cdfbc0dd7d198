// Closed-form SNRs (paper eqs. (12), (14) and docs/snr.md) against their limits and against
// direct numerical integration of the defining expectations of paper eq. (5).
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "support/error_message.hpp"
#include <wpg/wpg.hpp>

namespace {

using wpg::snr::QuadraticModel;
using wpg::snr::UpdatePower;
using wpg::testing::expect_invalid_argument;

// Composite Simpson weights on n (even) intervals of [a, b]; calls f(x, weight).
template <class F>
void simpson(double a, double b, int n, F&& f) {
  const double step = (b - a) / n;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    f(a + i * step, w * step / 3.0);
  }
}

// E|dw_par|^2 and E|dw_perp|^2 for the shell by quadrature over the polar angle theta between u
// and g: u.g/|g| = cos(theta) has density proportional to sin(theta)^(N-2) on [0, pi]. The noise
// is integrated analytically: E_v[(a + v)^2] = a^2 + sigma_v^2.
UpdatePower shell_power_by_quadrature(const QuadraticModel& m, double r) {
  double par = 0.0;
  double perp = 0.0;
  double norm = 0.0;
  simpson(0.0, std::numbers::pi, 4000, [&](double theta, double w) {
    const double t = std::cos(theta);
    const double density = w * std::pow(std::sin(theta), static_cast<double>(m.dim - 2));
    const double c = m.gradient_norm * r * t + m.baseline_error + 0.5 * m.curvature * r * r;
    const double c2 = c * c + m.noise_variance;
    par += density * c2 * r * r * t * t;
    perp += density * c2 * r * r * (1.0 - t * t);
    norm += density;
  });
  return {.parallel = par / norm, .perpendicular = perp / norm, .mean_norm_sq = 0.0};
}

// The same for z ~ N(0, sigma^2 I), by a 2-D quadrature over x = z.g/(|g| sigma) ~ N(0, 1) and
// the chi-distributed s = |z_perp| / sigma with N - 1 degrees of freedom.
UpdatePower gaussian_power_by_quadrature(const QuadraticModel& m, double sigma) {
  const double k = static_cast<double>(m.dim - 1);
  double par = 0.0;
  double perp = 0.0;
  double norm = 0.0;
  simpson(-12.0, 12.0, 600, [&](double x, double wx) {
    const double px = wx * std::exp(-0.5 * x * x);
    simpson(0.0, 12.0 + std::sqrt(k), 600, [&](double s, double ws) {
      const double ps = px * ws * std::pow(s, k - 1.0) * std::exp(-0.5 * s * s);
      const double z1 = sigma * x;
      const double zp2 = sigma * sigma * s * s;
      const double c =
          m.gradient_norm * z1 + m.baseline_error + 0.5 * m.curvature * (z1 * z1 + zp2);
      const double c2 = c * c + m.noise_variance;
      par += ps * c2 * z1 * z1;
      perp += ps * c2 * zp2;
      norm += ps;
    });
  });
  return {.parallel = par / norm, .perpendicular = perp / norm, .mean_norm_sq = 0.0};
}

TEST(SnrAnalytic, Eq12IsThreeOverNMinusOne) {
  for (wpg::Index n = 2; n <= 12; ++n) {
    EXPECT_DOUBLE_EQ(wpg::snr::noiseless_first_order_snr(n), 3.0 / static_cast<double>(n - 1));
    const QuadraticModel m{.dim = n, .gradient_norm = 1.7};
    EXPECT_DOUBLE_EQ(wpg::snr::snr(wpg::snr::gaussian_update_power(m, 0.4)),
                     3.0 / static_cast<double>(n - 1));
    EXPECT_DOUBLE_EQ(wpg::snr::snr(wpg::snr::shell_update_power(m, 0.4)),
                     3.0 / static_cast<double>(n - 1));
  }
}

TEST(SnrAnalytic, LargeNoiseLimitIsTheRandomWalk) {
  for (wpg::Index n : {2, 3, 7}) {
    const double walk = 1.0 / static_cast<double>(n - 1);
    EXPECT_DOUBLE_EQ(wpg::snr::snr_from_phi(n, std::numeric_limits<double>::infinity()), walk);
    const QuadraticModel m{
        .dim = n, .gradient_norm = 1.0, .curvature = 2.0, .noise_variance = 1e12};
    EXPECT_NEAR(wpg::snr::snr(wpg::snr::gaussian_update_power(m, 0.1)), walk, 1e-9);
    EXPECT_NEAR(wpg::snr::snr(wpg::snr::shell_update_power(m, 0.1)), walk, 1e-9);
  }
}

TEST(SnrAnalytic, GaussianPhiWithoutCurvatureIsPaperEq14) {
  for (wpg::Index n : {2, 5}) {
    for (double e : {0.0, -0.3, 1.2}) {
      for (double noise_std : {0.0, 0.5}) {
        for (double sigma : {0.1, 1.0}) {
          const QuadraticModel m{.dim = n,
                                 .gradient_norm = 2.5,
                                 .curvature = 0.0,
                                 .noise_variance = noise_std * noise_std,
                                 .baseline_error = e};
          EXPECT_NEAR(wpg::snr::gaussian_phi(m, sigma),
                      wpg::snr::paper_eq14_phi(e, noise_std, sigma, 2.5), 1e-12);
        }
      }
    }
  }
}

TEST(SnrAnalytic, ShellFirstOrderPhiIsNPlus2OverNTimesGaussianAtMatchedRms) {
  // (N + 2)(e^2 + sigma_v^2) / (r^2 |g|^2), with r^2 = N sigma^2 for matched RMS magnitude.
  const QuadraticModel m{
      .dim = 4, .gradient_norm = 1.3, .noise_variance = 0.2, .baseline_error = 0.4};
  const double sigma = 0.35;
  const double r = sigma * 2.0;
  EXPECT_NEAR(wpg::snr::shell_phi(m, r), 6.0 / 4.0 * wpg::snr::gaussian_phi(m, sigma), 1e-12);
}

struct QuadCase {
  wpg::Index dim;
  double curvature;
  double noise_variance;
  double baseline_error;
  double magnitude;
};

class SnrQuadrature : public ::testing::TestWithParam<QuadCase> {};

TEST_P(SnrQuadrature, ExactPowersMatchNumericalIntegration) {
  const QuadCase c = GetParam();
  const QuadraticModel m{.dim = c.dim,
                         .gradient_norm = 1.4,
                         .curvature = c.curvature,
                         .noise_variance = c.noise_variance,
                         .baseline_error = c.baseline_error};
  const UpdatePower shell = wpg::snr::shell_update_power(m, c.magnitude);
  const UpdatePower shell_q = shell_power_by_quadrature(m, c.magnitude);
  EXPECT_NEAR(shell.parallel, shell_q.parallel, 1e-9 * shell_q.parallel);
  EXPECT_NEAR(shell.perpendicular, shell_q.perpendicular, 1e-9 * shell_q.perpendicular);
  const double sigma = c.magnitude / std::sqrt(static_cast<double>(c.dim));
  const UpdatePower gauss = wpg::snr::gaussian_update_power(m, sigma);
  const UpdatePower gauss_q = gaussian_power_by_quadrature(m, sigma);
  EXPECT_NEAR(gauss.parallel, gauss_q.parallel, 1e-6 * gauss_q.parallel);
  EXPECT_NEAR(gauss.perpendicular, gauss_q.perpendicular, 1e-6 * gauss_q.perpendicular);
}

INSTANTIATE_TEST_SUITE_P(
    Grid, SnrQuadrature,
    ::testing::Values(QuadCase{2, 0.0, 0.0, 0.0, 0.5}, QuadCase{2, 2.0, 0.0, 0.0, 0.5},
                      QuadCase{2, 2.0, 0.65, 0.0, 1.1}, QuadCase{3, -1.0, 0.1, 0.4, 0.8},
                      QuadCase{5, 2.0, 0.3, -0.2, 1.5}, QuadCase{5, 0.5, 0.0, 1.0, 0.2}));

TEST(SnrAnalytic, AboutMeanDefinitionDiffersFromEq5) {
  // Noiseless first order: Gaussian 1/(N+1), shell 1/(N-1) (docs/snr.md).
  for (wpg::Index n : {2, 4, 9}) {
    const QuadraticModel m{.dim = n, .gradient_norm = 0.8};
    EXPECT_NEAR(wpg::snr::snr_about_mean(wpg::snr::gaussian_update_power(m, 0.3)),
                1.0 / static_cast<double>(n + 1), 1e-12);
    EXPECT_NEAR(wpg::snr::snr_about_mean(wpg::snr::shell_update_power(m, 0.3)),
                1.0 / static_cast<double>(n - 1), 1e-12);
  }
}

// The optimum against a dense scan of the exact SNR over the magnitude.
template <class Snr>
void expect_optimum(const wpg::snr::Optimum& opt, Snr&& snr_at) {
  double best = 0.0;
  double best_p = 0.0;
  for (int i = 1; i <= 20000; ++i) {
    const double p = 4.0 * opt.parameter * i / 20000.0;
    const double s = snr_at(p);
    if (s > best) {
      best = s;
      best_p = p;
    }
  }
  EXPECT_NEAR(opt.snr, best, 1e-9 * best);
  EXPECT_GE(opt.snr, best * (1.0 - 1e-12));
  EXPECT_NEAR(opt.parameter, best_p, 2e-3 * opt.parameter);
  EXPECT_NEAR(opt.snr, snr_at(opt.parameter), 1e-12);
}

TEST(SnrAnalytic, OptimalMagnitudesMaximiseTheExactSnr) {
  for (wpg::Index n : {2, 5}) {
    for (double e : {0.0, 0.3, -0.3}) {
      for (double nv : {0.05, 0.65}) {
        const QuadraticModel m{.dim = n,
                               .gradient_norm = 1.5,
                               .curvature = 2.0,
                               .noise_variance = nv,
                               .baseline_error = e};
        const auto shell = wpg::snr::optimal_shell(m);
        expect_optimum(shell,
                       [&](double r) { return wpg::snr::snr(wpg::snr::shell_update_power(m, r)); });
        EXPECT_DOUBLE_EQ(shell.magnitude, shell.parameter);
        const auto gauss = wpg::snr::optimal_gaussian(m);
        expect_optimum(
            gauss, [&](double s) { return wpg::snr::snr(wpg::snr::gaussian_update_power(m, s)); });
        EXPECT_DOUBLE_EQ(gauss.magnitude, gauss.parameter * std::sqrt(static_cast<double>(n)));
        EXPECT_GT(shell.snr, gauss.snr);  // docs/snr.md: the shell's optimum is always higher
      }
    }
  }
}

TEST(SnrAnalytic, OptimumLimits) {
  const double inf = std::numeric_limits<double>::infinity();
  const QuadraticModel flat{.dim = 3, .gradient_norm = 1.0, .noise_variance = 0.5};
  EXPECT_EQ(wpg::snr::optimal_shell(flat).parameter, inf);
  EXPECT_DOUBLE_EQ(wpg::snr::optimal_gaussian(flat).snr, 1.5);
  const QuadraticModel clean{.dim = 3, .gradient_norm = 1.0, .curvature = 2.0};
  EXPECT_EQ(wpg::snr::optimal_shell(clean).parameter, 0.0);
  EXPECT_DOUBLE_EQ(wpg::snr::optimal_shell(clean).snr, 1.5);
  // A baseline above J(w0) is cancelled by the shell's constant offset h r^2 / 2 at r^2 = -2e/h.
  const QuadraticModel offset{
      .dim = 3, .gradient_norm = 1.0, .curvature = 2.0, .baseline_error = -0.25};
  EXPECT_NEAR(wpg::snr::optimal_shell(offset).parameter, 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(wpg::snr::optimal_shell(offset).snr, 1.5);
}

TEST(SnrAnalytic, BadInputIsRejectedWithAClearMessage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_invalid_argument([] { wpg::snr::noiseless_first_order_snr(1); }, "dim");
  expect_invalid_argument([] { wpg::snr::gaussian_phi({.dim = 1}, 1.0); }, "dim must be >= 2");
  expect_invalid_argument([] { wpg::snr::shell_phi({.gradient_norm = 0.0}, 1.0); },
                          "gradient_norm must be finite and > 0 (the SNR of eq. (5) is undefined");
  expect_invalid_argument([&] { wpg::snr::shell_phi({.gradient_norm = nan}, 1.0); },
                          "gradient_norm");
  expect_invalid_argument([] { wpg::snr::shell_phi({}, -1.0); },
                          "radius must be finite and > 0 (got -1)");
  expect_invalid_argument([] { wpg::snr::gaussian_phi({}, -0.5); }, "sigma must be finite and > 0");
  expect_invalid_argument([] { wpg::snr::optimal_shell({.noise_variance = -1.0}); },
                          "noise_variance");
  expect_invalid_argument([] { wpg::snr::paper_eq14_phi(0.0, 1.0, 1.0, 0.0); }, "gradient_norm");
  expect_invalid_argument([] { wpg::snr::snr_from_phi(3, -1.0); }, "phi");
}

}  // namespace
