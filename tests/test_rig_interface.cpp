// RigInterface: the concept, the trajectory check every rig applies, RigStatus and sampling.
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

/// A minimal rig: what a user writing a new driver would start from.
struct LoopbackRig {
  wpg::RigInfo rig_info{};
  const wpg::RigInfo& info() const { return rig_info; }
  wpg::RigStatus run(std::span<const double> setpoints, const wpg::RunRequest& request,
                     wpg::StrokeRecord& record) {
    wpg::check_trajectory(rig_info, setpoints, request, 0.0);
    record.resize(static_cast<wpg::Index>(setpoints.size()) * request.periods);
    return {};
  }
  wpg::RigStatus stop() {
    return wpg::RigFault{wpg::RigFaultCode::emergency_stop, false, "e-stop"};
  }
};
struct InfoByValueIsFine : LoopbackRig {
  wpg::RigInfo info() const { return rig_info; }
};
struct MissingRun {
  const wpg::RigInfo& info() const;
  wpg::RigStatus stop();
};
static_assert(wpg::RigInterface<LoopbackRig>);
static_assert(wpg::RigInterface<InfoByValueIsFine>);
static_assert(!wpg::RigInterface<MissingRun>);

std::string message_of(const std::vector<double>& setpoints, const wpg::RunRequest& request,
                       double held = 0.0) {
  try {
    wpg::check_trajectory(wpg::RigInfo{}, setpoints, request, held);
  } catch (const wpg::InvalidArgument& e) {
    return e.what();
  }
  return "";
}

std::vector<double> sine(double amplitude, std::size_t n) {
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i)
    z[i] = amplitude *
           std::sin(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n));
  return z;
}

}  // namespace

TEST(RigInterface, AcceptsAValidPeriod) {
  EXPECT_EQ(message_of(sine(0.03, 1000), {}), "");
  EXPECT_EQ(message_of(sine(0.03, 500), {.period_s = 0.5, .periods = 3, .settling_periods = 2}),
            "");
}

TEST(RigInterface, NamesTheProblemOfABadTrajectory) {
  const wpg::RunRequest one{};
  EXPECT_EQ(message_of(sine(0.03, 999), one),
            "RigInterface::run: setpoints length must be period_s * sample_rate_hz = 1000 (one "
            "period sampled at the rig's rate) (got 999)");
  auto z = sine(0.03, 1000);
  z[7] = INFINITY;
  EXPECT_EQ(message_of(z, one), "RigInterface::run: setpoints[7] must be finite (got inf)");
  EXPECT_NE(
      message_of(sine(0.051, 1000), one).find("|setpoints[219]| must be <= limits.max_abs_z_m"),
      std::string::npos);
  // A 5 cm sine at 0.2 s: peak speed 1.57 m/s > 1 m/s.
  EXPECT_NE(message_of(sine(0.05, 200), {.period_s = 0.2}).find("velocity after setpoints["),
            std::string::npos);
  // A bump of 0.1 mm at sample 500: speeds stay below 0.3 m/s, the acceleration reaches
  // 100 m/s^2 from sample 499 on.
  z = sine(0.03, 1000);
  z[500] += 1e-4;
  EXPECT_NE(message_of(z, one).find("acceleration at setpoints[499] must be <= "
                                    "limits.max_abs_acceleration_m_s2"),
            std::string::npos);
  EXPECT_NE(message_of(sine(0.03, 1000), one, 0.01).find("where the rig holds the heave"),
            std::string::npos);
}

TEST(RigInterface, ASetpointAnUlpAboveTheLimitPassesOneAtTheNextScaleDoesNot) {
  // A stroke scaled to a peak equal to the limit may land an ulp or two above it.
  auto z = sine(0.05, 1000);
  z[250] = std::nextafter(std::nextafter(0.05, 1.0), 1.0);
  EXPECT_EQ(message_of(z, {}), "");
  z[250] = 0.05 * (1.0 + 1e-12);
  EXPECT_NE(message_of(z, {}).find("|setpoints[250]| must be <= limits.max_abs_z_m"),
            std::string::npos);
}

TEST(RigInterface, NamesTheProblemOfABadRequest) {
  const auto z = sine(0.03, 1000);
  EXPECT_NE(message_of(z, {.period_s = 0.1}).find("request.period_s must be in ["),
            std::string::npos);
  EXPECT_NE(message_of(z, {.period_s = 0.2005}).find("a whole number of samples"),
            std::string::npos);
  EXPECT_NE(message_of(z, {.periods = 0}).find("request.periods must be >= 1"), std::string::npos);
  EXPECT_NE(message_of(z, {.settling_periods = -2}).find("request.settling_periods"),
            std::string::npos);
  EXPECT_NE(message_of(z, {.periods = 10000, .settling_periods = 1}).find("limits.max_periods"),
            std::string::npos);
}

TEST(RigInterface, StatusIsSuccessOrAFault) {
  const wpg::RigStatus ok;
  EXPECT_TRUE(ok.ok());
  EXPECT_TRUE(static_cast<bool>(ok));
  LoopbackRig rig;
  const wpg::RigStatus stopped = rig.stop();
  ASSERT_FALSE(stopped);
  EXPECT_EQ(stopped.fault().code, wpg::RigFaultCode::emergency_stop);
  EXPECT_FALSE(stopped.fault().recoverable);
  EXPECT_EQ(stopped.fault().detail, "e-stop");
  EXPECT_STREQ(wpg::to_string(wpg::RigFaultCode::communication), "communication");
}

TEST(RigInterface, SamplesOnePeriodAtTheRigsRate) {
  std::vector<double> setpoints;
  const wpg::RigInfo info{.sample_rate_hz = 200.0};
  wpg::sample_trajectory([](double t) { return t; }, 0.5, info, setpoints);
  ASSERT_EQ(setpoints.size(), 100u);
  EXPECT_DOUBLE_EQ(setpoints[1], 0.005);
  EXPECT_DOUBLE_EQ(setpoints[99], 0.495);
  EXPECT_THROW(wpg::sample_trajectory([](double) { return 0.0; }, 0.5025, info, setpoints),
               wpg::InvalidArgument);
}

TEST(RigInterface, ValidatesItsLimits) {
  wpg::RigLimits limits;
  EXPECT_NO_THROW(limits.validate());
  limits.max_period_s = 0.1;
  EXPECT_THROW(limits.validate(), wpg::InvalidArgument);
  limits = {};
  limits.max_abs_velocity_m_s = -1.0;
  EXPECT_THROW(limits.validate(), wpg::InvalidArgument);
}
