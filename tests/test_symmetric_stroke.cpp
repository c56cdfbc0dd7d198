#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

const wpg::SymmetricStroke kStrokeUnderTest({.amplitude_m = 0.04, .period_s = 1.25});

TEST(SymmetricStroke, KnotLayoutFollowsThePaper) {
  wpg::Vector<5> w;
  w << 0.1, 0.2, 0.3, 0.4, 0.5;
  const auto y = wpg::SymmetricStroke::knot_values(w);
  // Knots 1 and 7 (t = 0, T/2) are zero; 2..6 are w; 8..12 are -w; knot 13 is knot 1 again.
  EXPECT_EQ(y(0), 0.0);
  EXPECT_EQ(y(6), 0.0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(y(1 + i), w(i));
    EXPECT_EQ(y(7 + i), -w(i));
  }
  // The waveform passes through the scaled knots at t = kT/12 and is odd about T/2.
  const auto z = kStrokeUnderTest.waveform(w);
  const double scale = z(1.25 * 3.0 / 12.0) / w(2);
  for (int k = 0; k <= 12; ++k) {
    const double t = 1.25 * k / 12.0;
    EXPECT_NEAR(z(t), scale * y(k % 12), 1e-15);
  }
  for (double t : {0.01, 0.2, 0.33, 0.61}) {
    EXPECT_NEAR(z(t + 0.625), -z(t), 1e-15);
    EXPECT_NEAR(z.velocity(t + 0.625), -z.velocity(t), 1e-13);
  }
}

TEST(SymmetricStroke, ExactPeakEqualsTheAmplitude) {
  for (const auto& w :
       {wpg::SymmetricStroke::square(), wpg::SymmetricStroke::sine(),
        wpg::SymmetricStroke::triangle(), wpg::Vector<5>(0.3, -1.0, 2.0, 0.1, 0.7)}) {
    const auto z = kStrokeUnderTest.waveform(w);
    EXPECT_NEAR(z.amplitude(), 0.04, 1e-15);
    double dense = 0.0;
    for (int i = 0; i < 100000; ++i)
      dense = std::max(dense, std::abs(z(1.25 * i / 100000.0)));
    EXPECT_LE(dense, 0.04 * (1.0 + 1e-14));
    EXPECT_NEAR(dense, 0.04, 1e-9);
  }
}

TEST(SymmetricStroke, PresetsHaveTheirShapes) {
  // Sine: knots on sin(2 pi k/12), so the spline is within spline error of the sine.
  const auto sine = kStrokeUnderTest.waveform(wpg::SymmetricStroke::sine());
  for (int i = 0; i < 50; ++i) {
    const double t = 1.25 * i / 50.0;
    EXPECT_NEAR(sine(t), 0.04 * std::sin(2.0 * std::numbers::pi * t / 1.25), 0.04 * 5e-3);
  }
  // Triangle: nearly constant speed away from the corners at T/4 and 3T/4.
  const auto triangle = kStrokeUnderTest.waveform(wpg::SymmetricStroke::triangle());
  const double nominal = 4.0 * 0.04 / 1.25;
  for (double fraction : {0.0, 0.05, 0.45, 0.5, 0.55}) {
    EXPECT_NEAR(std::abs(triangle.velocity(1.25 * fraction)), nominal, 0.06 * nominal);
  }
  // Square: the longest dwell near the peak, so the largest mean |z|.
  auto mean_abs = [](const wpg::StrokeWaveform& z) {
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i)
      sum += std::abs(z(z.period() * i / 1000.0));
    return sum / 1000.0;
  };
  const auto square = kStrokeUnderTest.waveform(wpg::SymmetricStroke::square());
  EXPECT_GT(mean_abs(square), mean_abs(sine));
  EXPECT_GT(mean_abs(sine), mean_abs(triangle));
}

TEST(SymmetricStroke, WaveformIsInvariantToPositiveScalingOfW) {
  const wpg::Vector<5> w(0.3, -1.0, 2.0, 0.1, 0.7);
  const auto reference = kStrokeUnderTest.waveform(w);
  for (double c : {1e-6, 0.5, 3.0, 1e6}) {
    const auto scaled = kStrokeUnderTest.waveform(c * w);
    for (int i = 0; i < 64; ++i) {
      const double t = 1.25 * i / 64.0;
      EXPECT_NEAR(scaled(t), reference(t), 1e-15);
      EXPECT_NEAR(scaled.velocity(t), reference.velocity(t), 1e-13);
    }
  }
  // A negative scale mirrors z, which is the same stroke half a period later.
  const auto mirrored = kStrokeUnderTest.waveform(-w);
  for (double t : {0.0, 0.3, 0.9})
    EXPECT_NEAR(mirrored(t), reference(t + 0.625), 1e-15);
}

// WP on a scale-invariant objective of the stroke: with fixed_norm, |w| stays put and the
// waveform after each update is the one of the renormalised w; without it, |w| drifts upward.
TEST(SymmetricStroke, FixedNormKeepsTheUpdateOnTheSphere) {
  const auto objective = [](const wpg::Vector<5>& w) {
    const auto z = kStrokeUnderTest.waveform(w);
    double sum = 0.0;  // mean squared speed: minimised by the triangle (sec. 7)
    for (int i = 0; i < 240; ++i)
      sum += std::pow(z.velocity(1.25 * i / 240.0), 2);
    return sum / 240.0 / std::pow(4 * 0.04 / 1.25, 2);
  };
  const wpg::Vector<5> w0 = wpg::SymmetricStroke::square();
  wpg::ShellWeightPerturbation<5> fixed(w0, wpg::ShellSampler<5>(0.1 * w0.norm()),
                                        {.learning_rate = 2.0, .fixed_norm = w0.norm()});
  wpg::ShellWeightPerturbation<5> free(w0, wpg::ShellSampler<5>(0.1 * w0.norm()),
                                       {.learning_rate = 2.0});
  wpg::Rng rng_a(5), rng_b(5);
  const double start = objective(w0);
  for (int i = 0; i < 300; ++i) {
    fixed.tell(objective(fixed.ask(rng_a)));
    free.tell(objective(free.ask(rng_b)));
    ASSERT_NEAR(fixed.parameters().norm(), w0.norm(), 1e-12);
  }
  EXPECT_GT(free.parameters().norm(), w0.norm() * 1.01);
  EXPECT_LT(objective(fixed.parameters()), start);
}

TEST(SymmetricStroke, TinyAndHugeWGiveTheSameStrokeAndPeak) {
  // Only the direction of w matters, so at every scale of w from 1e-300 to 1e300 the stroke is
  // the one of scale 1 and its played peak is the amplitude, 0.04 m. A / peak must not overflow
  // for a tiny w (or vanish for a huge one), and the spline's peak must be found at every scale:
  // the smoothed square's peak is an interior one that was missed beyond |w| ~ 1e153 and below
  // ~1e-200, which played it 1.2 % over the amplitude.
  for (const wpg::Vector<5>& w : {wpg::SymmetricStroke::square(), wpg::SymmetricStroke::sine(),
                                  wpg::SymmetricStroke::triangle()}) {
    const auto reference = kStrokeUnderTest.waveform(w);
    for (int exponent = -300; exponent <= 300; ++exponent) {
      const double scale = std::pow(10.0, exponent);
      const auto z = kStrokeUnderTest.waveform(scale * w);
      ASSERT_NEAR(z.amplitude(), 0.04, 1e-16) << w.transpose() << " at scale " << scale;
      double played_peak = 0.0;
      for (int k = 0; k < 500; ++k) {
        const double t = 1.25 * k / 500.0;
        played_peak = std::max(played_peak, std::abs(z(t)));
        ASSERT_NEAR(z(t), reference(t), 1e-15) << scale << " at t = " << t;
      }
      EXPECT_LE(played_peak, 0.04 + 1e-16) << scale;
    }
  }
}

TEST(SafetyEnvelope, AStrokeAtExactlyTheLimitPassesAndOneAboveItDoesNot) {
  // The scaled peak lands an ulp above the amplitude for about one stroke in five.
  const wpg::SymmetricStroke at_limit({.amplitude_m = 0.05, .period_s = 1.0});
  const wpg::SafetyEnvelope envelope(
      {.max_abs_z_m = 0.05, .max_abs_velocity_m_s = 1e9, .max_abs_acceleration_m_s2 = 1e12});
  wpg::Rng rng(3);
  int above = 0;
  for (int i = 0; i < 10000; ++i) {
    wpg::Vector<5> w;
    wpg::detail::fill_standard_normal(rng, w);
    const auto z = at_limit.waveform(w);
    above += z.amplitude() > 0.05;
    const auto violation = envelope.check(z);
    EXPECT_FALSE(violation) << violation->message();
  }
  EXPECT_GT(above, 0);  // the case the tolerance is for did occur
  const wpg::SymmetricStroke over({.amplitude_m = 0.05 * (1.0 + 1e-12), .period_s = 1.0});
  const auto violation = envelope.check(over.waveform(wpg::SymmetricStroke::sine()));
  ASSERT_TRUE(violation);
  EXPECT_STREQ(violation->quantity, "|z|");
}

TEST(SafetyEnvelope, NamesTheFirstLimitBrokenWithTheExactPeak) {
  const auto z = kStrokeUnderTest.waveform(wpg::SymmetricStroke::square());
  const auto velocity = wpg::SafetyEnvelope({.max_abs_velocity_m_s = 0.5 * z.peak_velocity(),
                                             .max_abs_acceleration_m_s2 = 1e12})
                            .check(z);
  ASSERT_TRUE(velocity);
  EXPECT_STREQ(velocity->quantity, "|z'|");
  EXPECT_EQ(velocity->value, z.peak_velocity());
  const auto acceleration =
      wpg::SafetyEnvelope(
          {.max_abs_velocity_m_s = 1e9, .max_abs_acceleration_m_s2 = z.peak_acceleration() / 2})
          .check(z);
  ASSERT_TRUE(acceleration);
  EXPECT_STREQ(acceleration->quantity, "|z''|");
  EXPECT_FALSE(wpg::SafetyEnvelope({.max_abs_velocity_m_s = 1e9, .max_abs_acceleration_m_s2 = 1e12})
                   .check(z));
}

TEST(SymmetricStroke, RejectsBadInput) {
  EXPECT_THROW(wpg::SymmetricStroke({.amplitude_m = -0.01}), wpg::InvalidArgument);
  EXPECT_THROW(wpg::SymmetricStroke({.period_s = std::numeric_limits<double>::infinity()}),
               wpg::InvalidArgument);
  try {
    (void)kStrokeUnderTest.waveform(wpg::Vector<5>::Zero());
    FAIL() << "expected InvalidArgument";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "SymmetricStroke: w must be non-zero (got 0)");
  }
  EXPECT_THROW((void)kStrokeUnderTest.waveform(wpg::Vector<5>(0, 1, std::nan(""), 0, 0)),
               wpg::InvalidArgument);
}

}  // namespace
