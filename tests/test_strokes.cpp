// FourierStroke and BaseWaveformStroke (paper sec. 6.1) against independent references, the
// envelope, and the spline stroke's scale-invariance and half-wave symmetry.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include <wpg/policy/base_waveform_stroke.hpp>
#include <wpg/policy/fourier_stroke.hpp>
#include <wpg/wpg.hpp>

namespace test_strokes {

// Reference values: /usr/bin/python3 tests/reference/stroke_reference.py (sympy derivatives of
// the definitions, peaks from a dense grid refined by scipy), amplitude 0.04 m, period 1.25 s.
// kFourier3: w = [0.3, -1.0, 0.45], amplitude 0.04 m, period 1.25 s
constexpr double kFourier3[][4] = {
    {0.0, 0.0, -0.05170163909907773, 0.0},
    {0.01625, -0.0009006970637556317, -0.0627809675455001, -1.3334759481702299},
    {0.125, -0.017707907213883697, -0.12411195825889083, 4.841390187451297},
    {0.29312499999999997, 0.037803305146501175, 0.22359237111428984, -10.89162475000383},
    {0.5125, -0.015824206065189785, 0.17355425465879132, 3.056107392296309},
    {0.625, -1.2596367076944192e-18, 0.05170163909907777, -2.0899215793705036e-15},
    {0.7725375, 0.019028228428666374, -0.016975668916099338, -7.49448706453547},
    {0.9712500000000001, -0.033521055377148855, 0.3676733705904233, 9.006205481630769},
    {1.125, 0.0177079072138837, -0.12411195825889054, -4.841390187451303},
    {1.24999875, 6.462704890402997e-08, -0.051701639166093806, 0.00010722572881305754},
    {-0.375, -0.019956621878423304, -0.5480093500291198, 3.219856044029915},
    {2.125, -0.01995662187842322, -0.5480093500291209, 3.2198560440299007},
};
constexpr double kFourier3Peaks[3] = {0.04, 0.5707148813019125, 11.86788910474306};
// kFourier5Square: w = [1.0, 0.3333333333333333, 0.2, 0.14285714285714285, 0.1111111111111111],
// amplitude 0.04 m, period 1.25 s
constexpr double kFourier5Square[][4] = {
    {0.0, 0.0, 1.0826097105783916, -0.0},
    {0.01625, 0.016959333722532846, 0.9672540744398822, -13.734149128362859},
    {0.125, 0.030309309131289486, 0.0, 9.258126025293883},
    {0.29312499999999997, 0.03501940828655883, 0.08996686289204511, -3.1174842811043355},
    {0.5125, 0.031052744333294902, 0.1187589026583749, 9.156913968065245},
    {0.625, 2.6376241746178994e-17, -1.0826097105783916, -2.1992093090650646e-14},
    {0.7725375, -0.03223258934732087, -0.14514916355713844, -2.619975958612413},
    {0.9712500000000001, -0.033525023645119036, 0.1089716328722191, -0.5981450268856343},
    {1.125, -0.030309309131289472, 7.26918758670904e-16, -9.258126025293913},
    {1.24999875, -1.3532621379764657e-06, 1.0826097098731862, 0.0011283285615824974},
    {-0.375, -0.03159275188878012, -5.73883230529661e-17, -5.721836555761587},
    {2.125, -0.03159275188878021, -2.5824745373834746e-16, -5.721836555761528},
};
constexpr double kFourier5SquarePeaks[3] = {0.04, 1.0826097105783916, 23.75109361581975};
// kBaseMixed: w = [0.7, -0.2, 0.5], amplitude 0.04 m, period 1.25 s
constexpr double kBaseMixed[][4] = {
    {0.0, 0.0, 0.3883082082624102, 0.0},
    {0.01625, 0.006225270969891866, 0.3728557257151769, -1.843842191312739},
    {0.125, 0.029783201704426655, 0.0937078198769232, -1.1053485827747012},
    {0.29312499999999997, 0.039705879119152285, 0.028715484572341035, -1.175631245995902},
    {0.5125, 0.02851639810344256, -0.10974805991591478, -1.4736520072922052},
    {0.625, 9.460575748653717e-18, -0.3883082082624102, -2.940703635393398e-15},
    {0.7725375, -0.03165995859043826, -0.0746486188786284, 0.6222242086398809},
    {0.9712500000000001, -0.03919011792304472, 0.04182781266860062, 0.6720951843562748},
    {1.125, -0.02978320170442666, 0.09370781987692313, 1.1053485827746994},
    {1.24999875, -4.853852603056918e-07, 0.3883082081681126, 0.0001508760393720814},
    {-0.375, -0.03779931976833327, -0.05260750293013592, 0.17993670369783768},
    {2.125, -0.03779931976833326, -0.05260750293013592, 0.17993670369783704},
};
constexpr double kBaseMixedPeaks[3] = {0.04, 0.3883082082624102, 3.4913444247729433};
// kBaseSquare: w = [1.0, 0.0, 0.0], amplitude 0.04 m, period 1.25 s
constexpr double kBaseSquare[][4] = {
    {0.0, 0.0, 0.5094744983081697, -0.0},
    {0.01625, 0.008156943137431663, 0.4872216177690714, -2.6559360769959945},
    {0.125, 0.03646713786453269, 0.07870236743332926, -1.7267975819227654},
    {0.29312499999999997, 0.03998707762059413, 0.001348504328289458, -0.07263034356585148},
    {0.5125, 0.03533572158274409, -0.10339792391661776, -2.2421696813408385},
    {0.625, 1.2412619616824046e-17, -0.5094744983081697, -4.233864218086242e-15},
    {0.7725375, -0.037866015859131866, -0.047968069726539574, 1.0511476045008779},
    {0.9712500000000001, -0.03995990539840698, 0.0024551357231743353, 0.08231355694667906},
    {1.125, -0.0364671378645327, 0.07870236743332915, 1.726797581922763},
    {1.24999875, -6.368431228509085e-07, 0.5094744981724053, 0.0002172230675602731},
    {-0.375, -0.039850816814296725, -0.0053275634304735565, 0.12308819484097065},
    {2.125, -0.039850816814296725, -0.005327563430473564, 0.12308819484097074},
};
constexpr double kBaseSquarePeaks[3] = {0.04, 0.5094744983081697, 5.053432318698083};
// kBaseTriangle: w = [0.0, 0.0, 1.0], amplitude 0.04 m, period 1.25 s
constexpr double kBaseTriangle[][4] = {
    {0.0, 0.0, 0.14377689082528147, -0.0},
    {0.01625, 0.0023362713324699236, 0.1437578165080847, -0.0023576135685723664},
    {0.125, 0.01791697443518711, 0.14229733260882074, -0.030798026970783404},
    {0.29312499999999997, 0.03935403200477371, 0.06336320550747132, -2.651923386480434},
    {0.5125, 0.016136014710707337, -0.14264390719279735, -0.024879263019276437},
    {0.625, 3.5029189123895354e-18, -0.14377689082528147, -3.504814046744066e-18},
    {0.7725375, -0.021115044003215188, -0.14144602549562232, 0.04590732854229759},
    {0.9712500000000001, -0.03820668181070363, 0.09379682661025558, 1.6274070836997245},
    {1.125, -0.017916974435187118, 0.14229733260882074, 0.03079802697078342},
    {1.24999875, -1.7972111353783832e-07, 0.1437768908251691, 1.7981834550262666e-07},
    {-0.375, -0.035024400257373585, -0.1226090383532948, 0.5720230872905246},
    {2.125, -0.03502440025737357, -0.12260903835329483, 0.5720230872905251},
};
constexpr double kBaseTrianglePeaks[3] = {0.04, 0.14377689082528147, 3.6317115744590813};

const wpg::SymmetricStrokeParams kParams{.amplitude_m = 0.04, .period_s = 1.25};
const wpg::FourierStroke<3> kFourier3Stroke(kParams);
const wpg::FourierStroke<> kFourier5Stroke(kParams, 5);
const wpg::BaseWaveformStroke kBase(kParams);

// Every value to 1e-9 relative to its own scale (|z| <= 0.04 m, |z'| ~ 1 m/s, |z''| ~ 10 m/s^2).
template <class W, std::size_t Rows>
void expect_matches(const W& z, const double (&rows)[Rows][4], const double (&peaks)[3]) {
  for (const auto& row : rows) {
    const double t = row[0];
    EXPECT_NEAR(z(t), row[1], 1e-9 * peaks[0]) << "z at t = " << t;
    EXPECT_NEAR(z.velocity(t), row[2], 1e-9 * peaks[1]) << "z' at t = " << t;
    EXPECT_NEAR(z.acceleration(t), row[3], 1e-9 * peaks[2]) << "z'' at t = " << t;
  }
  EXPECT_NEAR(z.amplitude(), peaks[0], 1e-9 * peaks[0]);
  EXPECT_NEAR(z.peak_velocity(), peaks[1], 1e-9 * peaks[1]);
  EXPECT_NEAR(z.peak_acceleration(), peaks[2], 1e-9 * peaks[2]);
}

TEST(FourierStroke, MatchesTheSympyScipyReference) {
  expect_matches(kFourier3Stroke.waveform({0.3, -1.0, 0.45}), kFourier3, kFourier3Peaks);
  Eigen::VectorXd w(5);
  w << 1.0, 1.0 / 3, 1.0 / 5, 1.0 / 7, 1.0 / 9;
  expect_matches(kFourier5Stroke.waveform(w), kFourier5Square, kFourier5SquarePeaks);
}

TEST(BaseWaveformStroke, MatchesTheSympyScipyReference) {
  expect_matches(kBase.waveform({0.7, -0.2, 0.5}), kBaseMixed, kBaseMixedPeaks);
  expect_matches(kBase.waveform(wpg::BaseWaveformStroke::square()), kBaseSquare, kBaseSquarePeaks);
  expect_matches(kBase.waveform(wpg::BaseWaveformStroke::triangle()), kBaseTriangle,
                 kBaseTrianglePeaks);
}

// The spline stroke's properties, for any of the new policies: half-wave symmetry, only the
// direction of w matters at every finite scale, and the sampled stroke never exceeds the exact
// peaks the envelope checks.
template <class P>
void expect_spline_stroke_properties(const P& policy, const typename P::Parameters& w) {
  const auto reference = policy.waveform(w);
  for (double t : {0.0, 0.01, 0.2, 0.33, 0.61, 1.1}) {
    EXPECT_NEAR(reference(t + 0.625), -reference(t), 1e-15);
    EXPECT_NEAR(reference.velocity(t + 0.625), -reference.velocity(t), 1e-13);
  }
  for (int exponent = -300; exponent <= 300; exponent += 25) {
    const double scale = std::pow(10.0, exponent);
    const auto z = policy.waveform(scale * w);
    ASSERT_NEAR(z.amplitude(), 0.04, 1e-16) << "at scale " << scale;
    for (int k = 0; k < 100; ++k) {
      const double t = 1.25 * k / 100.0;
      ASSERT_NEAR(z(t), reference(t), 1e-15) << scale << " at t = " << t;
      ASSERT_NEAR(z.acceleration(t), reference.acceleration(t), 1e-11) << scale << " at " << t;
    }
  }
  const auto mirrored = policy.waveform(-w);
  for (double t : {0.0, 0.3, 0.9})
    EXPECT_NEAR(mirrored(t), reference(t + 0.625), 1e-15);
  double z_peak = 0.0, v_peak = 0.0, a_peak = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double t = 1.25 * i / 100000.0;
    z_peak = std::max(z_peak, std::abs(reference(t)));
    v_peak = std::max(v_peak, std::abs(reference.velocity(t)));
    a_peak = std::max(a_peak, std::abs(reference.acceleration(t)));
  }
  EXPECT_LE(z_peak, reference.amplitude() * (1.0 + 1e-14));
  EXPECT_NEAR(z_peak, reference.amplitude(), 1e-9);
  EXPECT_LE(v_peak, reference.peak_velocity() * (1.0 + 1e-14));
  EXPECT_NEAR(v_peak, reference.peak_velocity(), 1e-6 * reference.peak_velocity());
  EXPECT_LE(a_peak, reference.peak_acceleration() * (1.0 + 1e-14));
  EXPECT_NEAR(a_peak, reference.peak_acceleration(), 1e-6 * reference.peak_acceleration());
  // The envelope: at exactly the exact peaks it passes, a hair below any of them it names it.
  const wpg::SafetyEnvelope at({.max_abs_z_m = reference.amplitude(),
                                .max_abs_velocity_m_s = reference.peak_velocity(),
                                .max_abs_acceleration_m_s2 = reference.peak_acceleration()});
  EXPECT_FALSE(at.check(reference));
  const auto violation =
      wpg::SafetyEnvelope({.max_abs_z_m = 1.0,
                           .max_abs_velocity_m_s = reference.peak_velocity() * (1.0 - 1e-9),
                           .max_abs_acceleration_m_s2 = 1e9})
          .check(reference);
  ASSERT_TRUE(violation);
  EXPECT_STREQ(violation->quantity, "|z'|");
  EXPECT_EQ(violation->value, reference.peak_velocity());
}

TEST(FourierStroke, HasTheSplineStrokesSymmetryScaleInvarianceAndExactPeaks) {
  expect_spline_stroke_properties(kFourier3Stroke, {0.3, -1.0, 0.45});
  expect_spline_stroke_properties(kFourier3Stroke, kFourier3Stroke.square());
  expect_spline_stroke_properties(kFourier5Stroke, kFourier5Stroke.triangle());
  static_assert(wpg::Policy<wpg::FourierStroke<3>>);
}

TEST(BaseWaveformStroke, HasTheSplineStrokesSymmetryScaleInvarianceAndExactPeaks) {
  for (const auto& w : {wpg::BaseWaveformStroke::square(), wpg::BaseWaveformStroke::sine(),
                        wpg::BaseWaveformStroke::triangle(), wpg::Vector<3>(0.7, -0.2, 0.5),
                        wpg::Vector<3>(1.0, -1.0, 0.0)})
    expect_spline_stroke_properties(kBase, w);
}

TEST(BaseWaveformStroke, PresetsAreTheirShapes) {
  // The sine is exactly a sine; the triangle nearly constant speed away from its corners; the
  // square nearly flat around its peak.
  const double omega = 2.0 * std::numbers::pi / 1.25;
  const auto sine = kBase.waveform(wpg::BaseWaveformStroke::sine());
  const auto triangle = kBase.waveform(wpg::BaseWaveformStroke::triangle());
  const auto square = kBase.waveform(wpg::BaseWaveformStroke::square());
  const double nominal = 4.0 * 0.04 / 1.25;
  for (int i = 0; i < 50; ++i)
    EXPECT_NEAR(sine(1.25 * i / 50.0), 0.04 * std::sin(omega * 1.25 * i / 50.0), 1e-16);
  for (double fraction : {0.0, 0.05, 0.45, 0.5, 0.55})
    EXPECT_NEAR(std::abs(triangle.velocity(1.25 * fraction)), nominal, 0.15 * nominal);
  for (double fraction : {0.15, 0.25, 0.35})
    EXPECT_GT(square(1.25 * fraction), 0.9 * 0.04);
}

TEST(FourierStroke, TheSquarePresetConvergesToTheSquareWave) {
  // Away from its jumps the partial sum of the square wave's series tends to its plateau, and its
  // peak to the Gibbs overshoot, (2 / pi) Si(pi) = 1.17898 times the plateau (9 % of the jump):
  // scaled to the amplitude, the plateau sits at 0.04 / 1.17898.
  const wpg::FourierStroke<> many(kParams, 40);
  const auto z = many.waveform(many.square());
  for (double fraction : {0.15, 0.25, 0.35})
    EXPECT_NEAR(z(1.25 * fraction), 0.04 / 1.17898, 0.04 * 0.015);
}

TEST(FourierStroke, RejectsBadInput) {
  EXPECT_THROW(wpg::FourierStroke<3>(kParams, 4), wpg::InvalidArgument);
  EXPECT_THROW(wpg::FourierStroke<>(kParams, 0), wpg::InvalidArgument);
  EXPECT_THROW((void)kFourier5Stroke.waveform(Eigen::VectorXd::Ones(4)), wpg::InvalidArgument);
  EXPECT_THROW((void)kFourier3Stroke.waveform(wpg::Vector<3>::Zero()), wpg::InvalidArgument);
  EXPECT_THROW((void)kBase.waveform(wpg::Vector<3>(0, std::nan(""), 1)), wpg::InvalidArgument);
  try {
    (void)kBase.waveform(wpg::Vector<3>::Zero());
    FAIL() << "expected InvalidArgument";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "BaseWaveformStroke: w must be non-zero (got 0)");
  }
}

}  // namespace test_strokes
