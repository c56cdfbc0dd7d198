// The Monte-Carlo SNR estimator against the closed forms of wpg/snr/analytic.hpp (which
// test_snr_analytic.cpp checks against numerical integration). Sample counts are modest and
// seeds fixed; intervals are +-4 standard errors so that a correct estimator fails a check with
// probability ~6e-5 per comparison.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/error_message.hpp"
#include <wpg/wpg.hpp>

namespace {

using wpg::snr::MonteCarloParams;
using wpg::snr::QuadraticModel;
using VectorX = wpg::Vector<wpg::Dynamic>;
using wpg::testing::expect_invalid_argument;

// J(w) = J0 + g.(w - w0) + (h/2)|w - w0|^2 written in absolute coordinates around a minimum, so
// that the gradient the estimator sees at w0 has norm |g|.
template <int N>
struct Bowl {
  wpg::Vector<N> center;  // the minimiser
  double curvature;
  double operator()(const wpg::Vector<N>& w) const {
    return 0.5 * curvature * (w - center).squaredNorm();
  }
};

// A plane J(w) = g.w, whose first-order model is exact (h = 0).
template <int N>
struct Plane {
  wpg::Vector<N> g;
  double operator()(const wpg::Vector<N>& w) const { return g.dot(w); }
};

constexpr double kZ = 4.0;

// The kernels that can run sampler S here: portable, and avx512 where the build and the CPU
// have it (snr::avx512_applies()). Every statistical and reproducibility test runs on each.
template <class S>
std::vector<wpg::snr::Kernel> kernels_for() {
  std::vector<wpg::snr::Kernel> out{wpg::snr::Kernel::portable};
  if (wpg::snr::avx512_applies<S>())
    out.push_back(wpg::snr::Kernel::avx512);
  return out;
}

void expect_covers(const wpg::snr::Estimate& e, double truth, const std::string& what) {
  EXPECT_LE(e.low, truth) << what << ": " << e.value << " +- " << e.standard_error;
  EXPECT_GE(e.high, truth) << what << ": " << e.value << " +- " << e.standard_error;
  EXPECT_LT(e.standard_error, 0.1 * truth) << what << ": interval uselessly wide";
}

// The dimension is a run-time value (the samplers of wpg::Dynamic size): each fixed size would
// compile the whole estimator once more.
void check_grid_point(int n, double curvature, double noise_var, double baseline_error,
                      double magnitude, std::uint64_t seed, wpg::snr::Kernel kernel) {
  const double g_norm = 1.2;
  // w0 = 0 and centre -g/h give gradient g = h (w0 - centre); h = 0 uses the plane.
  VectorX g = VectorX::Zero(n);
  g(0) = 0.6 * g_norm;
  g(n - 1) = 0.8 * g_norm;
  const VectorX w0 = VectorX::Zero(n);
  const QuadraticModel model{.dim = n,
                             .gradient_norm = g_norm,
                             .curvature = curvature,
                             .noise_variance = noise_var,
                             .baseline_error = baseline_error};
  MonteCarloParams<wpg::Dynamic> params{.samples = 40000,
                                        .seed = seed,
                                        .batches = 40,
                                        .threads = 2,
                                        .noise_std = std::sqrt(noise_var),
                                        .interval_z = kZ,
                                        .kernel = kernel};
  params.gradient = g;
  const std::string where =
      std::string(wpg::snr::kernel_name(kernel)) + " N=" + std::to_string(n) +
      " h=" + std::to_string(curvature) + " noise=" + std::to_string(noise_var) +
      " e=" + std::to_string(baseline_error) + " m=" + std::to_string(magnitude);
  auto run = [&](const auto& sampler) {
    if (curvature == 0.0) {
      params.baseline = 0.0 - baseline_error;  // J(w0) = 0
      return wpg::snr::monte_carlo(sampler, Plane<wpg::Dynamic>{g}, w0, params);
    }
    const Bowl<wpg::Dynamic> bowl{-g / curvature, curvature};
    params.baseline = bowl(w0) - baseline_error;
    return wpg::snr::monte_carlo(sampler, bowl, w0, params);
  };
  const auto shell = run(wpg::ShellSampler<>(n, magnitude));
  expect_covers(shell.snr, wpg::snr::snr(wpg::snr::shell_update_power(model, magnitude)),
                "shell " + where);
  expect_covers(shell.snr_about_mean,
                wpg::snr::snr_about_mean(wpg::snr::shell_update_power(model, magnitude)),
                "shell about-mean " + where);
  const double sigma = magnitude / std::sqrt(static_cast<double>(n));
  const auto gauss = run(wpg::GaussianSampler<>(n, sigma));
  expect_covers(gauss.snr, wpg::snr::snr(wpg::snr::gaussian_update_power(model, sigma)),
                "gaussian " + where);
  expect_covers(gauss.snr_about_mean,
                wpg::snr::snr_about_mean(wpg::snr::gaussian_update_power(model, sigma)),
                "gaussian about-mean " + where);
}

TEST(SnrMonteCarlo, AgreesWithEveryClosedFormOverAGrid) {
  for (const wpg::snr::Kernel kernel : kernels_for<wpg::ShellSampler<>>()) {
    std::uint64_t seed = 100;
    for (double curvature : {0.0, 2.0}) {
      for (double noise_var : {0.0, 0.4}) {
        for (double magnitude : {0.3, 1.2}) {
          check_grid_point(2, curvature, noise_var, 0.0, magnitude, ++seed, kernel);
          check_grid_point(5, curvature, noise_var, 0.0, magnitude, ++seed, kernel);
        }
      }
    }
    check_grid_point(3, 2.0, 0.1, 0.5, 0.7, ++seed, kernel);    // baseline below J(w0)
    check_grid_point(3, -1.0, 0.1, -0.3, 0.7, ++seed, kernel);  // concave, baseline above J(w0)
  }
}

TEST(SnrMonteCarlo, NoiselessFirstOrderGaussianGivesEq12) {
  for (int n : {2, 3, 6}) {
    const VectorX g = VectorX::LinSpaced(n, 1.0, 2.0);
    const auto plane = [&g](const VectorX& w) { return g.dot(w); };
    MonteCarloParams<wpg::Dynamic> params{
        .samples = 30000, .seed = 7, .batches = 30, .interval_z = kZ};
    const auto r =
        wpg::snr::monte_carlo(wpg::GaussianSampler<>(n, 0.5), plane, VectorX::Zero(n), params);
    expect_covers(r.snr, 3.0 / (n - 1.0), "eq. (12), N=" + std::to_string(n));
  }
}

TEST(SnrMonteCarlo, LargeNoiseGivesTheRandomWalkValue) {
  for (int n : {2, 4}) {
    const VectorX g = VectorX::Ones(n);
    const auto plane = [&g](const VectorX& w) { return g.dot(w); };
    MonteCarloParams<wpg::Dynamic> params{
        .samples = 30000, .seed = 9, .batches = 30, .noise_std = 1e3, .interval_z = kZ};
    const auto r =
        wpg::snr::monte_carlo(wpg::ShellSampler<>(n, 0.01), plane, VectorX::Zero(n), params);
    expect_covers(r.snr, 1.0 / (n - 1.0), "random walk, N=" + std::to_string(n));
  }
}

TEST(SnrMonteCarlo, AntitheticPairsKeepTheMarginalSnr) {
  // Eq. (5) depends only on the marginal law of one update, which mirroring does not change;
  // the batch-means interval stays valid although consecutive draws are dependent.
  const QuadraticModel model{
      .dim = 3, .gradient_norm = 1.0, .curvature = 2.0, .noise_variance = 0.2};
  const VectorX g = VectorX::Unit(3, 0);
  const Bowl<wpg::Dynamic> bowl{-g / 2.0, 2.0};
  MonteCarloParams<wpg::Dynamic> params{
      .samples = 40000, .seed = 3, .batches = 40, .noise_std = std::sqrt(0.2), .interval_z = kZ};
  const auto r = wpg::snr::monte_carlo(wpg::Antithetic(wpg::GaussianSampler<>(3, 0.4)), bowl,
                                       VectorX::Zero(3), params);
  expect_covers(r.snr, wpg::snr::snr(wpg::snr::gaussian_update_power(model, 0.4)), "antithetic");
}

TEST(SnrMonteCarlo, FiniteDifferenceGradientMatchesTheGivenOne) {
  const wpg::Vector<5> g(0.5, -1.0, 0.25, 2.0, -0.75);
  const Bowl<5> bowl{wpg::Vector<5>(1.0, 2.0, -1.0, 0.5, 0.0), 2.0};
  const wpg::Vector<5> w0 = bowl.center + g / 2.0;
  MonteCarloParams<5> params{.samples = 2000, .seed = 5, .batches = 10};
  const auto fd = wpg::snr::monte_carlo(wpg::ShellSampler<5>(0.3), bowl, w0, params);
  params.gradient = g;
  const auto given = wpg::snr::monte_carlo(wpg::ShellSampler<5>(0.3), bowl, w0, params);
  EXPECT_NEAR(fd.snr.value, given.snr.value, 1e-8 * given.snr.value);
}

TEST(SnrMonteCarlo, ReproducibleFromTheSeedForAnyThreadCount) {
  const Bowl<5> bowl{wpg::Vector<5>::Constant(-0.3), 2.0};
  for (const wpg::snr::Kernel kernel : kernels_for<wpg::ShellSampler<5>>()) {
    MonteCarloParams<5> params{.samples = 20000,
                               .seed = 11,
                               .batches = 16,
                               .threads = 1,
                               .noise_std = 0.5,
                               .kernel = kernel};
    const wpg::ShellSampler<5> shell(0.7);
    const auto one = wpg::snr::monte_carlo(shell, bowl, wpg::Vector<5>::Zero(), params);
    params.threads = 2;
    const auto two = wpg::snr::monte_carlo(shell, bowl, wpg::Vector<5>::Zero(), params);
    params.threads = 5;
    const auto five = wpg::snr::monte_carlo(shell, bowl, wpg::Vector<5>::Zero(), params);
    const char* name = wpg::snr::kernel_name(kernel);
    EXPECT_EQ(one.snr.value, two.snr.value) << name;
    EXPECT_EQ(one.snr.standard_error, two.snr.standard_error) << name;
    EXPECT_EQ(one.snr_about_mean.value, five.snr_about_mean.value) << name;
    EXPECT_EQ(one.kernel, kernel) << name;
    params.seed = 12;
    const auto other = wpg::snr::monte_carlo(shell, bowl, wpg::Vector<5>::Zero(), params);
    EXPECT_NE(one.snr.value, other.snr.value) << name;
    EXPECT_EQ(one.samples, 20000u) << name;
  }
}

TEST(SnrMonteCarlo, BadInputIsRejectedWithAClearMessage) {
  const Bowl<wpg::Dynamic> bowl{VectorX::Zero(2), 2.0};
  const wpg::ShellSampler<> unit(2, 1.0);
  expect_invalid_argument(
      [&] { wpg::snr::monte_carlo(wpg::ShellSampler<>(1, 1.0), bowl, VectorX::Ones(1)); },
      "sampler dim must be >= 2");
  // At the minimum the finite-difference gradient is zero: the SNR is undefined.
  expect_invalid_argument([&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Zero(2)); },
                          "finite-difference gradient norm must be > 0");
  MonteCarloParams<wpg::Dynamic> params;
  params.gradient = VectorX::Zero(2);
  expect_invalid_argument(
      [&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Ones(2), params); },
      "gradient norm must be > 0 (the SNR of eq. (5) is undefined at a zero gradient)");
  params.gradient = VectorX::Unit(2, 0);
  (*params.gradient)(1) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid_argument([&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Ones(2), params); },
                          "gradient[1] must be finite (got nan)");
  expect_invalid_argument([] { wpg::ShellSampler<2> bad(-1.0); },
                          "radius must be finite and > 0 (got -1)");
  expect_invalid_argument([] { wpg::GaussianSampler<2> bad(-0.1); }, "sigma");
  params.gradient.reset();
  params.samples = 10;
  expect_invalid_argument([&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Ones(2), params); },
                          "samples must be >= 2 * batches");
  params = {.threads = 0};
  expect_invalid_argument([&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Ones(2), params); },
                          "threads");
  params = {.block = 0};
  expect_invalid_argument([&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Ones(2), params); },
                          "block must be >= 1 (got 0)");
  params = {.noise_std = -1.0};
  expect_invalid_argument([&] { wpg::snr::monte_carlo(unit, bowl, VectorX::Ones(2), params); },
                          "noise_std");
}

TEST(SnrMonteCarlo, ExceptionsFromTheCostReachTheCaller) {
  int calls = 0;
  const auto failing = [calls](const VectorX& w) mutable {
    if (++calls > 10)
      throw std::runtime_error("rig offline");
    return w.sum();
  };
  MonteCarloParams<wpg::Dynamic> params{.samples = 1000, .batches = 10, .threads = 2};
  EXPECT_THROW(
      wpg::snr::monte_carlo(wpg::ShellSampler<>(2, 1.0), failing, VectorX::Zero(2), params),
      std::runtime_error);
}

namespace test_snr_monte_carlo {

// The quartic of docs/snr.md, J(w) = |w|^2 + |w|^4 / 4, with w0 = e_1 (|grad J| = 3,
// J(w0) = 5/4): non-quadratic, so no mode reaches zero variance (on a quadratic the shell's
// exact-noise control-variate estimate is exact).
struct Quartic {
  double operator()(const wpg::Vector<5>& w) const {
    const double w2 = w.squaredNorm();
    return w2 + 0.25 * w2 * w2;
  }
};
// tests/reference/snr_quartic_reference.py: eq. (5) by exact Gauss quadrature at noise variance
// 0.3 and RMS magnitude 0.8.
constexpr double kQuarticShellSnr = 0.5031080694012632;
constexpr double kQuarticGaussianSnr = 0.46547999764306036;
constexpr double kQuarticNoiseVar = 0.3;
constexpr double kQuarticMagnitude = 0.8;

wpg::Vector<5> unit_point() {
  wpg::Vector<5> w0 = wpg::Vector<5>::Zero();
  w0(0) = 1.0;
  return w0;
}

// Coverage: over 200 seeds, the share of 95 % intervals that contain the truth, for every
// variance-reduction mode. 200 Bernoulli(0.95) draws have a standard deviation of 1.5 %; the bar
// 93 ... 97 % is the issue's.
struct Mode {
  const char* name;
  bool exact_noise;
  bool control_variates;
};
constexpr Mode kModes[] = {{"plain", false, false},
                           {"exact noise", true, false},
                           {"control variates", false, true},
                           {"exact noise + control variates", true, true}};
constexpr int kCoverageSeeds = 200;

template <class Sampler>
double coverage(const Sampler& sampler, const Mode& mode, double truth, wpg::snr::Kernel kernel) {
  const wpg::Vector<5> w0 = unit_point();
  int covered = 0;
  for (int seed = 0; seed < kCoverageSeeds; ++seed) {
    MonteCarloParams<5> params{.samples = 12800,
                               .seed = 1000 + static_cast<std::uint64_t>(seed),
                               .batches = 64,
                               .noise_std = std::sqrt(kQuarticNoiseVar),
                               .exact_noise = mode.exact_noise,
                               .control_variates = mode.control_variates,
                               .kernel = kernel};
    params.gradient = 3.0 * w0;
    const auto r = wpg::snr::monte_carlo(sampler, Quartic{}, w0, params);
    covered += (r.snr.low <= truth && truth <= r.snr.high) ? 1 : 0;
  }
  return static_cast<double>(covered) / kCoverageSeeds;
}

}  // namespace test_snr_monte_carlo

using test_snr_monte_carlo::kCoverageSeeds;
using test_snr_monte_carlo::kModes;
using test_snr_monte_carlo::kQuarticMagnitude;
using test_snr_monte_carlo::kQuarticNoiseVar;
using test_snr_monte_carlo::Mode;
using test_snr_monte_carlo::Quartic;
using test_snr_monte_carlo::unit_point;

TEST(SnrMonteCarlo, IntervalsCoverTheTruthInEveryMode) {
  const double m = kQuarticMagnitude;
  for (const wpg::snr::Kernel kernel : kernels_for<wpg::ShellSampler<5>>()) {
    const std::string name = wpg::snr::kernel_name(kernel);
    for (const Mode& mode : kModes) {
      const double shell = test_snr_monte_carlo::coverage(
          wpg::ShellSampler<5>(m), mode, test_snr_monte_carlo::kQuarticShellSnr, kernel);
      EXPECT_GE(shell, 0.93) << name << ", shell, " << mode.name;
      EXPECT_LE(shell, 0.97) << name << ", shell, " << mode.name;
      const double gauss =
          test_snr_monte_carlo::coverage(wpg::GaussianSampler<5>(m / std::sqrt(5.0)), mode,
                                         test_snr_monte_carlo::kQuarticGaussianSnr, kernel);
      EXPECT_GE(gauss, 0.93) << name << ", gaussian, " << mode.name;
      EXPECT_LE(gauss, 0.97) << name << ", gaussian, " << mode.name;
    }
  }
}

// The sweep (common random numbers over magnitude x noise): every cell is calibrated on its
// own; over 200 seeds the share of covering intervals, pooled over the cells, is 93-97 %.
// Without control variates: the Gaussian on the Fig. 4 bowl (N = 5), against the closed forms.
// (With them the bowl's estimate is exact: SweepWithControlsIsExactOnTheBowl.)
TEST(SnrMonteCarlo, SweepCellsAreEachCalibrated) {
  const Bowl<5> bowl{wpg::Vector<5>::Zero(), 2.0};
  const wpg::Vector<5> w0 = unit_point();
  const std::vector<double> magnitudes{0.3, 0.8, 1.5};
  const double rms_to_sigma = 1.0 / std::sqrt(5.0);
  const std::vector<double> noise_vars{0.0, 0.5};
  for (const Mode& mode : kModes) {
    if (mode.control_variates)
      continue;
    int covered = 0;
    int total = 0;
    for (int seed = 0; seed < kCoverageSeeds; ++seed) {
      MonteCarloParams<5> params{.samples = 6400,
                                 .seed = 5000 + static_cast<std::uint64_t>(seed),
                                 .batches = 64,
                                 .exact_noise = mode.exact_noise,
                                 .control_variates = mode.control_variates};
      params.gradient = 2.0 * w0;
      const auto r = wpg::snr::monte_carlo_sweep(wpg::GaussianSampler<5>(rms_to_sigma), bowl, w0,
                                                 magnitudes, {0.0, std::sqrt(0.5)}, params);
      for (std::size_t k = 0; k < magnitudes.size(); ++k) {
        for (std::size_t j = 0; j < noise_vars.size(); ++j) {
          const QuadraticModel model{
              .dim = 5, .gradient_norm = 2.0, .curvature = 2.0, .noise_variance = noise_vars[j]};
          const double truth =
              wpg::snr::snr(wpg::snr::gaussian_update_power(model, magnitudes[k] * rms_to_sigma));
          const auto& e = r.at(k, j).snr;
          covered += (e.low <= truth && truth <= e.high) ? 1 : 0;
          ++total;
        }
      }
    }
    const double share = static_cast<double>(covered) / total;
    EXPECT_GE(share, 0.93) << mode.name;
    EXPECT_LE(share, 0.97) << mode.name;
  }
}

// With control variates: the Gaussian on the quartic at RMS magnitudes 0.3 and 0.8 x noise
// variances 0 and 0.5, against tests/reference/snr_quartic_reference.py's Gauss quadrature.
TEST(SnrMonteCarlo, SweepCellsWithControlsAreEachCalibrated) {
  constexpr double kQuarticGaussianGrid[2][2] = {{0.6495286025522535, 0.3792478839653292},
                                                 {0.4755754868263937, 0.45923714629747553}};
  const wpg::Vector<5> w0 = unit_point();
  const std::vector<double> magnitudes{0.3, 0.8};
  const double rms_to_sigma = 1.0 / std::sqrt(5.0);
  for (const Mode& mode : kModes) {
    if (!mode.control_variates)
      continue;
    int covered = 0;
    int total = 0;
    for (int seed = 0; seed < kCoverageSeeds; ++seed) {
      MonteCarloParams<5> params{.samples = 25600,
                                 .seed = 5000 + static_cast<std::uint64_t>(seed),
                                 .batches = 64,
                                 .threads = 2,
                                 .exact_noise = mode.exact_noise,
                                 .control_variates = true};
      params.gradient = 3.0 * w0;
      const auto r = wpg::snr::monte_carlo_sweep(wpg::GaussianSampler<5>(rms_to_sigma), Quartic{},
                                                 w0, magnitudes, {0.0, std::sqrt(0.5)}, params);
      for (std::size_t k = 0; k < 2; ++k) {
        for (std::size_t j = 0; j < 2; ++j) {
          const auto& e = r.at(k, j).snr;
          covered += (e.low <= kQuarticGaussianGrid[k][j] && kQuarticGaussianGrid[k][j] <= e.high);
          ++total;
        }
      }
    }
    const double share = static_cast<double>(covered) / total;
    EXPECT_GE(share, 0.93) << mode.name;
    EXPECT_LE(share, 0.97) << mode.name;
  }
}

// On the bowl, c^2 z_par^2 and c^2 |z_perp|^2 are polynomials of degree 6 in z_par and
// |z_perp|^2, so the Gaussian's degree-6 controls with exact noise leave no variance: every
// cell of a sweep equals the closed form to rounding.
TEST(SnrMonteCarlo, SweepWithControlsIsExactOnTheBowl) {
  const Bowl<5> bowl{wpg::Vector<5>::Zero(), 2.0};
  const wpg::Vector<5> w0 = unit_point();
  const std::vector<double> magnitudes{0.3, 0.8, 1.5};
  const double rms_to_sigma = 1.0 / std::sqrt(5.0);
  MonteCarloParams<5> params{
      .samples = 6400, .seed = 3, .batches = 64, .exact_noise = true, .control_variates = true};
  params.gradient = 2.0 * w0;
  const auto r = wpg::snr::monte_carlo_sweep(wpg::GaussianSampler<5>(rms_to_sigma), bowl, w0,
                                             magnitudes, {0.0, std::sqrt(0.5)}, params);
  for (std::size_t k = 0; k < magnitudes.size(); ++k) {
    for (std::size_t j = 0; j < 2; ++j) {
      const QuadraticModel model{
          .dim = 5, .gradient_norm = 2.0, .curvature = 2.0, .noise_variance = j == 0 ? 0.0 : 0.5};
      const double truth =
          wpg::snr::snr(wpg::snr::gaussian_update_power(model, magnitudes[k] * rms_to_sigma));
      EXPECT_NEAR(r.at(k, j).snr.value, truth, 1e-9 * truth) << k << ", " << j;
      EXPECT_LT(r.at(k, j).snr.standard_error, 1e-9 * truth) << k << ", " << j;
    }
  }
}

// A quartic cost, where no mode can reach zero variance: every mode estimates the same SNR, and
// exact noise and control variates each shrink the standard error. At noise variance 3 (where
// the noise is a large part of the variance; at the benchmark's 0.3 exact noise gains 2 %) the
// standard errors, averaged over 8 seeds, are about 0.80 (exact noise), 0.67 (controls) and 0.03
// (both) of the plain one; the bound 0.9 is 2.8 standard deviations of that average away.
TEST(SnrMonteCarlo, VarianceReductionShrinksTheIntervalOnAQuartic) {
  const wpg::Vector<5> w0 = unit_point();
  constexpr int kSeeds = 8;
  for (const wpg::snr::Kernel kernel : kernels_for<wpg::ShellSampler<5>>()) {
    double plain_se = 0.0;
    double plain_value = 0.0;
    for (const Mode& mode : kModes) {
      double se = 0.0;
      double value = 0.0;
      for (int seed = 0; seed < kSeeds; ++seed) {
        MonteCarloParams<5> params{.samples = 64000,
                                   .seed = 21 + static_cast<std::uint64_t>(seed),
                                   .batches = 64,
                                   .threads = 2,
                                   .noise_std = std::sqrt(3.0),
                                   .exact_noise = mode.exact_noise,
                                   .control_variates = mode.control_variates,
                                   .kernel = kernel};
        params.gradient = 3.0 * w0;
        const auto r = wpg::snr::monte_carlo(wpg::ShellSampler<5>(0.8), Quartic{}, w0, params);
        se += r.snr.standard_error / kSeeds;
        value += r.snr.value / kSeeds;
      }
      const std::string where = std::string(wpg::snr::kernel_name(kernel)) + ", " + mode.name;
      if (!mode.exact_noise && !mode.control_variates) {
        plain_se = se;
        plain_value = value;
        continue;
      }
      EXPECT_NEAR(value, plain_value, 4.0 * plain_se / std::sqrt(kSeeds)) << where;
      EXPECT_LT(se, 0.9 * plain_se) << where;
    }
  }
}

TEST(SnrMonteCarlo, VarianceReductionIsReproducibleForAnyThreadCount) {
  const Bowl<5> bowl{wpg::Vector<5>::Constant(-0.3), 2.0};
  for (const wpg::snr::Kernel kernel : kernels_for<wpg::GaussianSampler<5>>()) {
    MonteCarloParams<5> params{.samples = 20000,
                               .seed = 11,
                               .batches = 16,
                               .threads = 1,
                               .exact_noise = true,
                               .control_variates = true,
                               .kernel = kernel};
    const wpg::GaussianSampler<5> gauss(0.3);
    const auto one = wpg::snr::monte_carlo_sweep(gauss, bowl, wpg::Vector<5>::Zero(), {1.0, 2.0},
                                                 {0.0, 0.5}, params);
    params.threads = 3;
    const auto three = wpg::snr::monte_carlo_sweep(gauss, bowl, wpg::Vector<5>::Zero(), {1.0, 2.0},
                                                   {0.0, 0.5}, params);
    for (std::size_t c = 0; c < one.cells.size(); ++c) {
      EXPECT_EQ(one.cells[c].snr.value, three.cells[c].snr.value) << wpg::snr::kernel_name(kernel);
      EXPECT_EQ(one.cells[c].snr.standard_error, three.cells[c].snr.standard_error)
          << wpg::snr::kernel_name(kernel);
    }
  }
}

TEST(SnrMonteCarlo, SweepRejectsBadGrids) {
  const Bowl<wpg::Dynamic> bowl{VectorX::Zero(2), 2.0};
  const wpg::ShellSampler<> unit(2, 1.0);
  const VectorX w0 = VectorX::Ones(2);
  expect_invalid_argument([&] { wpg::snr::monte_carlo_sweep(unit, bowl, w0, {}, {0.0}); },
                          "scales must be at least one");
  expect_invalid_argument(
      [&] {
        wpg::snr::monte_carlo_sweep(unit, bowl, w0, {1.0, -2.0}, {0.0});
      },
      "scale must be finite and > 0 (got -2)");
  expect_invalid_argument([&] { wpg::snr::monte_carlo_sweep(unit, bowl, w0, {1.0}, {-0.1}); },
                          "noise std");
  MonteCarloParams<wpg::Dynamic> params{.noise_std = 0.5};
  expect_invalid_argument(
      [&] { wpg::snr::monte_carlo_sweep(unit, bowl, w0, {1.0}, {0.0}, params); },
      "noise_std must be 0 in a sweep");
}

// The quartic as a BlockCost: J of every column of the block, counting its calls and the
// largest block it was handed (shared by the estimator's copies).
struct BlockQuartic {
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  std::shared_ptr<std::atomic<long>> widest = std::make_shared<std::atomic<long>>(0);
  void operator()(const Eigen::Ref<const wpg::snr::PointBlock<5>>& points,
                  Eigen::Ref<Eigen::VectorXd> values) const {
    ++*calls;
    long seen = *widest;
    while (points.cols() > seen && !widest->compare_exchange_weak(seen, points.cols())) {
    }
    for (Eigen::Index j = 0; j < points.cols(); ++j)
      values(j) = test_snr_monte_carlo::Quartic{}(points.col(j));
  }
};

// A cost of whole blocks gives the per-point result to the bit, for every kernel, mode, block
// size and thread count, and is called once for the set-up (the gradient's 2 N points and
// J(w0)) and once per block of every batch (the avx512 kernel's blocks are a multiple of 16).
template <class S>
void check_block_cost(const S& sampler, const std::string& name) {
  const wpg::Vector<5> w0 = test_snr_monte_carlo::unit_point();
  const std::vector<double> scales{0.5, 1.0};
  const std::vector<double> noise{0.0, 0.4};
  for (const wpg::snr::Kernel kernel : kernels_for<S>()) {
    for (const bool reduced : {false, true}) {
      MonteCarloParams<5> params{.samples = 3001,
                                 .seed = 9,
                                 .batches = 6,
                                 .exact_noise = reduced,
                                 .control_variates = reduced,
                                 .kernel = kernel};
      const auto per_point = wpg::snr::monte_carlo_sweep(sampler, test_snr_monte_carlo::Quartic{},
                                                         w0, scales, noise, params);
      for (const wpg::Index block : {1, 7, 256, 600}) {
        for (const unsigned threads : {1u, 3u}) {
          params.block = block;
          params.threads = threads;
          const BlockQuartic cost;
          const auto blocked =
              wpg::snr::monte_carlo_sweep(sampler, cost, w0, scales, noise, params);
          const std::string where =
              name + " " + wpg::snr::kernel_name(kernel) + (reduced ? " reduced" : " plain") +
              " block=" + std::to_string(block) + " threads=" + std::to_string(threads);
          for (std::size_t c = 0; c < per_point.cells.size(); ++c) {
            EXPECT_EQ(blocked.cells[c].snr.value, per_point.cells[c].snr.value) << where;
            EXPECT_EQ(blocked.cells[c].snr.standard_error, per_point.cells[c].snr.standard_error)
                << where;
            EXPECT_EQ(blocked.cells[c].snr_about_mean.value,
                      per_point.cells[c].snr_about_mean.value)
                << where;
          }
          // One batch of 501 samples and five of 500, ceil(samples / block) calls each, with the
          // block of a batch of n samples at most n.
          const auto batch_block = [&](wpg::Index n) {
            const wpg::Index b = std::min(block, n);
            return kernel == wpg::snr::Kernel::avx512 ? (b + 15) / 16 * 16 : b;
          };
          const auto blocks = [&](wpg::Index n) {
            return static_cast<int>((n + batch_block(n) - 1) / batch_block(n));
          };
          EXPECT_EQ(*cost.calls, 1 + blocks(501) + 5 * blocks(500)) << where;
          const long widest = std::min<long>(batch_block(501), 501);
          EXPECT_EQ(*cost.widest, std::max<long>(11, widest * 2)) << where;
        }
      }
    }
  }
}

TEST(SnrMonteCarlo, BlockCostGivesThePerPointResultToTheBit) {
  check_block_cost(wpg::ShellSampler<5>(0.8), "shell");
  check_block_cost(wpg::GaussianSampler<5>(0.3), "gaussian");
  check_block_cost(wpg::Antithetic<wpg::ShellSampler<5>>(wpg::ShellSampler<5>(0.8)),
                   "antithetic shell");
}

// The control sums of a block, added entry by entry over the samples, equal the per-sample
// updates h h^T (upper triangle), h t^T and h to the bit, for the shell's 4 and the
// Gaussian's 15 controls, exact (4 targets) and drawn (6) noise, two scales, on top of
// existing sums.
template <int K, int T>
void check_control_sums() {
  constexpr wpg::Index kSamples = 37;
  constexpr wpg::Index kScales = 2;
  wpg::Rng rng(3);
  auto normal = [&rng] {
    return wpg::detail::standard_normal(rng, wpg::detail::normal_ziggurat());
  };
  Eigen::Matrix<double, K, Eigen::Dynamic> h(K, kSamples);
  Eigen::Matrix<double, T, Eigen::Dynamic> t(T, kSamples * kScales);
  h = h.unaryExpr([&](double) { return normal(); });
  t = t.unaryExpr([&](double) { return normal(); });
  Eigen::Matrix<double, K, 1> sum = Eigen::Matrix<double, K, 1>::Constant(0.25);
  Eigen::Matrix<double, K, K> products = Eigen::Matrix<double, K, K>::Constant(0.5);
  Eigen::Matrix<double, K, Eigen::Dynamic> cross =
      Eigen::Matrix<double, K, Eigen::Dynamic>::Constant(K, T * kScales, 0.75);
  Eigen::Matrix<double, K, 1> naive_sum = sum;
  Eigen::Matrix<double, K, K> naive_products = products;
  Eigen::Matrix<double, K, Eigen::Dynamic> naive_cross = cross;
  for (wpg::Index i = 0; i < kSamples; ++i) {
    for (int r = 0; r < K; ++r) {
      naive_sum(r) += h(r, i);
      for (int c = r; c < K; ++c)
        naive_products(r, c) += h(r, i) * h(c, i);
      for (wpg::Index k = 0; k < kScales; ++k)
        for (int j = 0; j < T; ++j)
          naive_cross(r, k * T + j) += h(r, i) * t(j, i * kScales + k);
    }
  }
  wpg::detail::accumulate_controls(h, t, kSamples, sum, products, cross);
  const std::string where = "K=" + std::to_string(K) + " T=" + std::to_string(T);
  for (int r = 0; r < K; ++r) {
    EXPECT_EQ(sum(r), naive_sum(r)) << where;
    for (int c = 0; c < K; ++c)  // the lower triangle is left alone
      EXPECT_EQ(products(r, c), c >= r ? naive_products(r, c) : 0.5) << where;
    for (wpg::Index j = 0; j < T * kScales; ++j)
      EXPECT_EQ(cross(r, j), naive_cross(r, j)) << where;
  }
}

TEST(SnrMonteCarlo, BlockControlSumsEqualThePerSampleSumsToTheBit) {
  check_control_sums<4, 4>();
  check_control_sums<4, 6>();
  check_control_sums<15, 4>();
  check_control_sums<15, 6>();
}

TEST(SnrMonteCarlo, TheAvx512KernelIsRefusedWhereItCannotRun) {
  const wpg::Antithetic<wpg::ShellSampler<5>> mirrored(wpg::ShellSampler<5>(0.5));
  const Bowl<5> bowl{wpg::Vector<5>::Zero(), 2.0};
  const wpg::Vector<5> w0 = test_snr_monte_carlo::unit_point();
  MonteCarloParams<5> params{.samples = 640, .kernel = wpg::snr::Kernel::avx512};
  expect_invalid_argument([&] { wpg::snr::monte_carlo(mirrored, bowl, w0, params); },
                          "params.kernel = avx512 needs a ShellSampler or a GaussianSampler; "
                          "use Kernel::automatic or Kernel::portable");
  params.kernel = wpg::snr::Kernel::automatic;
  EXPECT_EQ(wpg::snr::monte_carlo(mirrored, bowl, w0, params).kernel, wpg::snr::Kernel::portable);
  EXPECT_EQ(wpg::snr::monte_carlo(wpg::ShellSampler<5>(0.5), bowl, w0, params).kernel,
            wpg::snr::avx512_applies<wpg::ShellSampler<5>>() ? wpg::snr::Kernel::avx512
                                                             : wpg::snr::Kernel::portable);
}

#if WPG_SNR_AVX512

// log16() and cos_sin16() of the avx512 kernel's Box-Muller transform, on arrays.
[[gnu::target("avx512f")]] void box_muller_parts(const float* u, const float* turn, float* log_u,
                                                 float* cosine, float* sine) {
  wpg::detail::F32x16 a, b, c, s;
  __builtin_memcpy(&a, u, sizeof(a));
  __builtin_memcpy(&b, turn, sizeof(b));
  a = wpg::detail::log16(a);
  wpg::detail::cos_sin16(b, c, s);
  __builtin_memcpy(log_u, &a, sizeof(a));
  __builtin_memcpy(cosine, &c, sizeof(c));
  __builtin_memcpy(sine, &s, sizeof(s));
}

// The logarithm is good to 2 ulp of float over the radii's whole range [2^-33, 1), and the
// cosine and sine to 2^-22 absolute, against the C library in double.
TEST(SnrMonteCarlo, TheAvx512BoxMullerPartsAreAccurate) {
  if (!wpg::detail::avx512_available())
    GTEST_SKIP() << "this CPU has no AVX-512F";
  wpg::Rng rng(5);
  double worst_log = 0.0;
  double worst_trig = 0.0;
  for (int round = 0; round < 20000; ++round) {
    std::array<float, 16> u{}, turn{}, log_u{}, cosine{}, sine{};
    for (std::size_t l = 0; l < 16; ++l) {
      // log-uniform over [2^-33, 1), and the turns on a grid of 2^-24 as the kernel draws them
      u[l] = static_cast<float>(std::exp2(-33.0 * wpg::detail::uniform01(rng)));
      u[l] = std::min(u[l], 0x1.fffffep-1f);
      turn[l] = static_cast<float>(rng() >> 40) * 0x1.0p-24f;
    }
    box_muller_parts(u.data(), turn.data(), log_u.data(), cosine.data(), sine.data());
    for (std::size_t l = 0; l < 16; ++l) {
      const double exact = std::log(static_cast<double>(u[l]));
      const double ulp = std::nextafter(std::abs(static_cast<float>(exact)), 1.0f) -
                         std::abs(static_cast<float>(exact));
      worst_log = std::max(worst_log, std::abs(log_u[l] - exact) / ulp);
      const double angle = 2.0 * std::numbers::pi * static_cast<double>(turn[l]);
      worst_trig = std::max(
          {worst_trig, std::abs(cosine[l] - std::cos(angle)), std::abs(sine[l] - std::sin(angle))});
    }
  }
  EXPECT_LE(worst_log, 2.0);
  EXPECT_LE(worst_trig, 0x1.0p-22);
}

// The kernel's float32 normals have the normal law: over 1.3 M draws (5 rows of 16 x 16384)
// the moments 1 ... 6 are within 5 standard errors of 0, 1, 0, 3, 0, 15, the Kolmogorov-Smirnov
// distance to Phi is below its 1e-6 critical value, no draw is beyond sqrt(66 ln 2) = 6.76, the
// two halves of a Box-Muller pair (rows 0 and 1) are uncorrelated, and filling in two calls
// gives the same stream as in one (the sine half of a pair waits for the next call).
TEST(SnrMonteCarlo, TheAvx512NormalsHaveTheNormalLaw) {
  if (!wpg::detail::avx512_available())
    GTEST_SKIP() << "this CPU has no AVX-512F";
  constexpr wpg::Index kRows = 5;
  constexpr wpg::Index kGroups = 1 << 14;
  constexpr wpg::Index kStride = 16 * kGroups;
  std::vector<double> normals(static_cast<std::size_t>(kRows * kStride));
  wpg::Rng seed(17);
  wpg::detail::NormalLanes lanes(seed);
  lanes.fill(normals.data(), kStride, kRows, kGroups);

  std::vector<double> x = normals;
  const auto n = static_cast<double>(x.size());
  const double normal_moments[] = {0.0, 1.0, 0.0, 3.0, 0.0, 15.0};
  const double moments_of_square[] = {1.0, 3.0, 15.0, 105.0, 945.0, 10395.0};  // E z^(2k)
  std::array<double, 6> sums{};
  for (const double v : x) {
    double power = 1.0;
    for (double& sum : sums)
      sum += power *= v;
  }
  for (int k = 1; k <= 6; ++k) {
    const double sum = sums[static_cast<std::size_t>(k - 1)];
    const double mean = normal_moments[k - 1];
    const double sd = std::sqrt(moments_of_square[k - 1] - mean * mean);
    EXPECT_NEAR(sum / n, mean, 5.0 * sd / std::sqrt(n)) << "moment " << k;
  }
  double pair = 0.0;
  for (wpg::Index i = 0; i < kStride; ++i)
    pair += x[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(kStride + i)];
  EXPECT_NEAR(pair / static_cast<double>(kStride), 0.0,
              5.0 / std::sqrt(static_cast<double>(kStride)));
  std::sort(x.begin(), x.end());
  double distance = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double phi = 0.5 * std::erfc(-x[i] / std::numbers::sqrt2);
    distance = std::max({distance, std::abs(phi - static_cast<double>(i) / n),
                         std::abs(phi - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(distance, std::sqrt(-std::log(0.5e-6) / (2.0 * n)));
  EXPECT_LE(std::max(-x.front(), x.back()), std::sqrt(66.0 * std::numbers::ln2));

  std::vector<double> split(normals.size());
  wpg::Rng seed_again(17);
  wpg::detail::NormalLanes again(seed_again);
  again.fill(split.data(), kStride, kRows, 3);
  again.fill(split.data() + 16 * 3, kStride, kRows, kGroups - 3);
  EXPECT_EQ(split, normals);
}

#endif  // WPG_SNR_AVX512

}  // namespace
