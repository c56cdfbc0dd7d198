// ZeroPhaseLowPass against scipy.signal.filtfilt, the Butterworth response, zero phase, and the
// ends of a step and a ramp.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/error_message.hpp"
#include <wpg/reward/lowpass.hpp>

namespace {

using wpg::ZeroPhaseLowPass;
using wpg::ZeroPhaseLowPassParams;
using wpg::testing::invalid_argument_message;

// Amplitude response of the forward-backward digital Butterworth: one pass has
// |H|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2N)) (bilinear transform of
// 1 / (1 + (f / fc)^(2N)) with pre-warping); two passes multiply the amplitude by |H| twice.
double filtfilt_gain(int order, double f, double fc, double fs) {
  const double ratio = std::tan(std::numbers::pi * f / fs) / std::tan(std::numbers::pi * fc / fs);
  return 1.0 / (1.0 + std::pow(ratio, 2.0 * order));
}

// Least-squares sine and cosine coefficients of y over samples [begin, end), which must hold a
// whole number of cycles of f, so the discrete sums are orthogonal.
struct Quadrature {
  double sine;
  double cosine;
};
Quadrature project(const Eigen::VectorXd& y, double f, double fs, Eigen::Index begin,
                   Eigen::Index end) {
  double s = 0.0;
  double c = 0.0;
  for (Eigen::Index i = begin; i < end; ++i) {
    const double phase = 2.0 * std::numbers::pi * f * static_cast<double>(i) / fs;
    s += y(i) * std::sin(phase);
    c += y(i) * std::cos(phase);
  }
  const double n = static_cast<double>(end - begin);
  return {2.0 * s / n, 2.0 * c / n};
}

Eigen::VectorXd sine(Eigen::Index n, double f, double fs) {
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i)
    y(i) = std::sin(2.0 * std::numbers::pi * f * static_cast<double>(i) / fs);
  return y;
}

struct ScipyCase {
  int order;
  double cutoff_hz;
  int padlen;
  std::vector<double> every_tenth;
};

// Printed by tests/reference/lowpass_reference.py (scipy 1.10.1, numpy 1.24.2).
const std::vector<ScipyCase> kScipy = {
    {4, 50.0, 15, {0.51241753340336105,  0.36465525568556179,  0.85956860559580051,
                   1.0494299527958901,   1.101230412386365,    0.95465702317507617,
                   0.6587389517555271,   0.27138190634874981,  -0.12581098140348274,
                   -0.46089546015072091, -0.62770497678011894, -0.72731555615138432,
                   0.068073967758978796, 0.92066720726540519,  1.2714501834123932,
                   1.7605381171613304,   2.1614109144720186,   2.4329432968174589,
                   2.5610154799351945,   2.3732202851739626}},
    {3, 120.0, 60, {0.50000000004094691,  0.80287647529436679,  0.96401591875144643,
                    0.92493288234639282,  0.75239843115383387,  0.5265307769041081,
                    0.31186498058551476,  0.1391449298424256,   0.0055209921745987527,
                    -0.10907704320514236, -0.21833409919839217, -0.30147302100374268,
                    0.27274196292571418,  0.7153626296348552,   0.94473504063153269,
                    1.3265328089811661,   1.8146583796298641,   2.3061264063569715,
                    2.6716005575117854,   2.7974837810893298}},
    {2, 30.0, 199, {0.50000000000014289,  0.47530706013350277,  0.79754144836706276,
                    1.04900958467317,     1.0965797448752286,   0.95161258801622939,
                    0.65579237378404909,  0.27149131249573671,  -0.12392292040799406,
                    -0.45911726702221806, -0.67477900758417941, -0.61287156005573773,
                    0.053008808656028965, 0.83342428709217864,  1.3205094452793866,
                    1.7581641355119553,   2.158101466934724,    2.4294758926630675,
                    2.5057880890907049,   2.4713550080766673}},
    {1, 10.0, 100, {0.5000159163327218,   0.58439566575481683,  0.720403978062365,
                    0.81506353314556712,  0.81799778850480276,  0.71492750717631437,
                    0.52201321450575888,  0.27886635479172411,  0.040024984344936794,
                    -0.13394946773011107, -0.18362325500683208, -0.053146960141808787,
                    0.31491181362131532,  0.77835400709171365,  1.208729428249137,
                    1.6068771865536049,   1.9494696082979648,   2.2123817013618985,
                    2.3899014764804623,   2.512032159234181}},
};

TEST(ZeroPhaseLowPass, MatchesScipyFiltfiltOnAFixedSignal) {
  const double fs = 1000.0;
  const Eigen::Index n = 200;
  Eigen::VectorXd x(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    x(i) = std::sin(2 * std::numbers::pi * 7 * t) + 0.5 * std::cos(2 * std::numbers::pi * 90 * t) +
           3 * t + (i >= 120 ? 1 : 0);
  }
  for (const ScipyCase& c : kScipy) {
    ZeroPhaseLowPass filter({.order = c.order,
                             .cutoff_hz = c.cutoff_hz,
                             .sample_rate_hz = fs,
                             .pad_samples = c.padlen});
    Eigen::VectorXd y(n);
    filter.apply(x, y);
    for (std::size_t k = 0; k < c.every_tenth.size(); ++k) {
      EXPECT_NEAR(y(static_cast<Eigen::Index>(10 * k)), c.every_tenth[k], 1e-12)
          << "order " << c.order << ", sample " << 10 * k;
    }
  }
}

TEST(ZeroPhaseLowPass, AmplitudeResponseIsTheSquaredButterworthMagnitude) {
  const double fs = 1000.0;
  const double fc = 20.0;
  const Eigen::Index n = 4000;  // 4 s; the gain is measured over the central 2 s
  for (int order : {2, 3, 4}) {
    ZeroPhaseLowPass filter({.order = order, .cutoff_hz = fc, .sample_rate_hz = fs});
    for (double f : {2.0, 10.0, 20.0, 25.0, 40.0}) {
      Eigen::VectorXd y(n);
      filter.apply(sine(n, f, fs), y);
      const Quadrature q = project(y, f, fs, 1000, 3000);
      const double measured = std::hypot(q.sine, q.cosine);
      EXPECT_NEAR(measured, filtfilt_gain(order, f, fc, fs), 1e-9)
          << "order " << order << ", f = " << f << " Hz";
    }
    // At the cutoff the forward-backward gain is exactly 1/2 (-6 dB).
    EXPECT_DOUBLE_EQ(filtfilt_gain(order, fc, fc, fs), 0.5);
  }
}

TEST(ZeroPhaseLowPass, AFilteredSineShowsNoLag) {
  const double fs = 1000.0;
  ZeroPhaseLowPass filter({.order = 4, .cutoff_hz = 20.0, .sample_rate_hz = fs});
  for (double f : {1.0, 5.0, 15.0}) {
    const Eigen::Index n = 3000;
    Eigen::VectorXd y(n);
    filter.apply(sine(n, f, fs), y);
    const Quadrature q = project(y, f, fs, 1000, 2000);
    const double lag_s = std::atan2(-q.cosine, q.sine) / (2.0 * std::numbers::pi * f);
    EXPECT_LT(std::abs(lag_s), 1e-9) << "f = " << f << " Hz";
    // A single causal pass of the same filter lags by its group delay, milliseconds here: the
    // measurement above would see it.
  }
}

TEST(ZeroPhaseLowPass, AStepDoesNotRingAtTheEnds) {
  const double fs = 1000.0;
  const Eigen::Index n = 2000;
  ZeroPhaseLowPass filter({.order = 4, .cutoff_hz = 20.0, .sample_rate_hz = fs});
  Eigen::VectorXd x(n);
  for (Eigen::Index i = 0; i < n; ++i)
    x(i) = i < n / 2 ? 5.0 : 6.0;  // a 5 N load, then +1 N
  Eigen::VectorXd y(n);
  filter.apply(x, y);
  // Stated bound: within 1e-9 of the step's levels over the first and last 0.2 s (the slowest
  // pole of the order-4 20 Hz filter decays as exp(-48 t / s)); no start-up transient at all.
  for (Eigen::Index i = 0; i < 200; ++i) {
    EXPECT_NEAR(y(i), 5.0, 1e-9) << i;
    EXPECT_NEAR(y(n - 1 - i), 6.0, 1e-9) << n - 1 - i;
  }
  EXPECT_NEAR(y(0), 5.0, 1e-12);
  EXPECT_NEAR(y(n - 1), 6.0, 1e-12);
  // Around the step itself the Butterworth overshoots; filtfilt's response is symmetric and
  // stays below 7 % of the step for order 4 (scipy: 6.82 %).
  EXPECT_LT(y.maxCoeff() - 6.0, 0.07);
  EXPECT_GT(y.minCoeff() - 5.0, -0.07);
  EXPECT_NEAR(y.maxCoeff() - 6.0, 5.0 - y.minCoeff(), 1e-9);
}

TEST(ZeroPhaseLowPass, ARampPassesUnchangedIncludingItsEnds) {
  const double fs = 1000.0;
  const Eigen::Index n = 1000;
  Eigen::VectorXd x(n);
  for (Eigen::Index i = 0; i < n; ++i)
    x(i) = 2.0 + 3.0 * static_cast<double>(i) / fs;
  Eigen::VectorXd y(n);
  // The automatic padding (6 cutoff periods) lets the start-up transient decay: within 1e-8 of
  // the ramp's rise over the record everywhere (scipy measures 3.4e-9).
  ZeroPhaseLowPass filter({.order = 4, .cutoff_hz = 20.0, .sample_rate_hz = fs});
  EXPECT_EQ(filter.pad_length(n), 300);
  filter.apply(x, y);
  EXPECT_LT((y - x).cwiseAbs().maxCoeff(), 1e-8 * 3.0);
  // scipy's default padding, 3 (N + 1) = 15 samples, rings at the ends by 0.6 % of the rise.
  ZeroPhaseLowPass short_pad(
      {.order = 4, .cutoff_hz = 20.0, .sample_rate_hz = fs, .pad_samples = 15});
  short_pad.apply(x, y);
  EXPECT_GT((y - x).cwiseAbs().maxCoeff(), 1e-3 * 3.0);
}

TEST(ZeroPhaseLowPass, OutputMayAliasInputAndPaddingIsCappedByTheLength) {
  ZeroPhaseLowPass filter({.order = 2, .cutoff_hz = 5.0, .sample_rate_hz = 100.0});
  EXPECT_EQ(filter.pad_length(1000), 120);
  EXPECT_EQ(filter.pad_length(50), 49);
  Eigen::VectorXd x = sine(50, 3.0, 100.0);
  Eigen::VectorXd separate(50);
  filter.apply(x, separate);
  filter.apply(x, x);
  EXPECT_EQ(x, separate);
}

TEST(ZeroPhaseLowPass, FiltersTheColumnsOfAMatrixAsSeparateSignals) {
  ZeroPhaseLowPass filter({.order = 3, .cutoff_hz = 8.0, .sample_rate_hz = 200.0});
  Eigen::MatrixXd x(300, 5);
  for (Eigen::Index j = 0; j < 5; ++j)
    x.col(j) = sine(300, 1.0 + static_cast<double>(j), 200.0);
  Eigen::MatrixXd y(300, 5);
  filter.apply(x, y);  // three interleaved columns, then two single ones
  for (Eigen::Index j = 0; j < 5; ++j) {
    Eigen::VectorXd alone(300);
    filter.apply(x.col(j), alone);
    EXPECT_LT((y.col(j) - alone).cwiseAbs().maxCoeff(), 1e-15) << j;
  }
}

TEST(ZeroPhaseLowPass, RejectsBadParametersAndSignals) {
  EXPECT_EQ(invalid_argument_message([] { ZeroPhaseLowPass({.order = 0}); }),
            "ZeroPhaseLowPass: order must be in [1, 8] (got 0)");
  EXPECT_EQ(invalid_argument_message(
                [] { ZeroPhaseLowPass({.cutoff_hz = 500.0, .sample_rate_hz = 1000.0}); }),
            "ZeroPhaseLowPass: cutoff_hz must be in (0, sample_rate_hz / 2) = (0, 500) (got 500)");
  EXPECT_EQ(invalid_argument_message([] { ZeroPhaseLowPass({.sample_rate_hz = -1.0}); }),
            "ZeroPhaseLowPass: sample_rate_hz must be finite and > 0 (got -1)");
  ZeroPhaseLowPass filter;
  Eigen::VectorXd one(1);
  one << 1.0;
  EXPECT_EQ(invalid_argument_message([&] { filter.apply(one, one); }),
            "ZeroPhaseLowPass: signal length must be >= 2 samples (got 1)");
  Eigen::VectorXd in = Eigen::VectorXd::Zero(10);
  Eigen::VectorXd out(9);
  EXPECT_EQ(invalid_argument_message([&] { filter.apply(in, out); }),
            "ZeroPhaseLowPass: output length must be equal to the input length 10 (got 9)");
  Eigen::MatrixXd two(10, 2);
  EXPECT_EQ(invalid_argument_message([&] { filter.apply(two, in); }),
            "ZeroPhaseLowPass: output columns must be equal to the input columns 2 (got 1)");
}

}  // namespace
