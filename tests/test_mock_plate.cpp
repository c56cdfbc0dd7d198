// MockPlate: the physics claims of docs/mock-plate.md, its sensors, determinism, faults, bad input,
// and the stroke that is optimal for the cost of transport.
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "mock_plate_optimum.hpp"
#include <wpg/wpg.hpp>

namespace {

using wpg::testing::recorded;

using Parameters = wpg::SymmetricStroke::Parameters;

wpg::MockPlateParams noise_free() {
  return wpg::MockPlateParams{}.noise_free();
}

/// One period of the stroke w at the default amplitude and period, sampled at the plate's rate.
std::vector<double> stroke_setpoints(const wpg::MockPlate& plate, const Parameters& w) {
  const wpg::SymmetricStroke stroke;
  const auto z = stroke.waveform(w);
  std::vector<double> setpoints;
  wpg::sample_trajectory(z, z.period(), plate.info(), setpoints);
  return setpoints;
}

std::vector<double> sine_setpoints(const wpg::MockPlate& plate, double amplitude, double period) {
  std::vector<double> setpoints;
  wpg::sample_trajectory(
      [&](double t) { return amplitude * std::sin(2.0 * std::numbers::pi * t / period); }, period,
      plate.info(), setpoints);
  return setpoints;
}

void run_ok(wpg::MockPlate& plate, const std::vector<double>& setpoints, double period, int periods,
            int settling, wpg::StrokeRecord& record) {
  const wpg::RigStatus status = plate.run(
      setpoints, {.period_s = period, .periods = periods, .settling_periods = settling}, record);
  ASSERT_TRUE(status.ok()) << status.fault().detail;
}

/// Steady reward of stroke w on the noise-free plate.
double steady_reward(const Parameters& w) {
  const auto z = wpg::SymmetricStroke().waveform(w);
  const auto truth = wpg::steady_state_truth(noise_free(), z, z.period());
  EXPECT_TRUE(truth.has_value());
  return truth ? truth->reward : 0.0;
}

double r_squared(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
    syy += y[i] * y[i];
  }
  const double cov = sxy - sx * sy / n;
  return cov * cov / ((sxx - sx * sx / n) * (syy - sy * sy / n));
}

}  // namespace

// --- the concept ---------------------------------------------------------------------------

struct NoStop {
  const wpg::RigInfo& info() const;
  wpg::RigStatus run(std::span<const double>, const wpg::RunRequest&, wpg::StrokeRecord&);
};
struct ThrowsAwayStatus {
  const wpg::RigInfo& info() const;
  void run(std::span<const double>, const wpg::RunRequest&, wpg::StrokeRecord&);
  wpg::RigStatus stop();
};
static_assert(wpg::RigInterface<wpg::MockPlate>);
static_assert(!wpg::RigInterface<NoStop>);
static_assert(!wpg::RigInterface<ThrowsAwayStatus>);

TEST(MockPlate, InfoDescribesThePapersPlate) {
  const wpg::MockPlate plate;
  // 72 x 5 x 0.3175 cm of titanium at 4.506 g/cm^3 (paper sec. 2).
  EXPECT_NEAR(plate.info().plate_mass_kg, 4506.0 * 0.72 * 0.05 * 0.003175, 1e-12);
  EXPECT_EQ(plate.info().sample_rate_hz, 1000.0);
  EXPECT_EQ(plate.info().samples_per_period(1.0), 1000u);
  EXPECT_EQ(plate.info().samples_per_period(0.0015), 0u);  // 1.5 samples
  EXPECT_EQ(plate.info().samples_per_period(1e300), 0u);
  EXPECT_EQ(plate.info().samples_per_period(std::nan("")), 0u);
}

// --- bad input -----------------------------------------------------------------------------

TEST(MockPlate, RejectsBadTrajectoriesBeforeAnythingMoves) {
  wpg::MockPlate plate;
  plate.spin(1.0);
  const wpg::MockPlateState before = plate.state();
  wpg::StrokeRecord record;
  const std::vector<double> good = sine_setpoints(plate, 0.03, 1.0);
  const auto expect_rejected = [&](std::vector<double> setpoints, wpg::RunRequest request,
                                   const std::string& words) {
    try {
      (void)plate.run(setpoints, request, record);
      ADD_FAILURE() << "accepted; expected an error containing: " << words;
    } catch (const wpg::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
    EXPECT_EQ(plate.state().time_s, before.time_s);
    EXPECT_EQ(plate.state().angle_rad, before.angle_rad);
    EXPECT_EQ(plate.state().z_m, before.z_m);
  };
  const wpg::RunRequest one{.period_s = 1.0, .periods = 1, .settling_periods = 0};
  expect_rejected(std::vector<double>(999, 0.0), one, "setpoints length must be");
  auto nan = good;
  nan[123] = std::nan("");
  expect_rejected(nan, one, "setpoints[123] must be finite");
  auto high = good;
  for (double& z : high)
    z *= 2.0;  // 6 cm > 5 cm
  expect_rejected(high, one, "limits.max_abs_z_m");
  auto jump = good;
  jump[500] += 0.002;  // 2 m/s for one sample
  expect_rejected(jump, one, "limits.max_abs_velocity_m_s");
  auto kink = good;
  kink[500] += 0.0001;  // 0.1 m/s velocity change within 1 ms: 100 m/s^2
  expect_rejected(kink, one, "limits.max_abs_acceleration_m_s2");
  auto shifted = good;
  for (double& z : shifted)
    z += 0.01;  // starts 1 cm from where the heave is held
  expect_rejected(shifted, one, "start the trajectory where the rig holds the heave");
  expect_rejected(good, {.period_s = 1.0, .periods = 0, .settling_periods = 0}, "request.periods");
  expect_rejected(good, {.period_s = 1.0, .periods = 1, .settling_periods = -1},
                  "request.settling_periods");
  expect_rejected(good, {.period_s = 20.0, .periods = 1, .settling_periods = 0},
                  "request.period_s");
  expect_rejected(good, {.period_s = 1.0, .periods = 9000, .settling_periods = 2000},
                  "limits.max_periods");
}

TEST(MockPlate, RejectsBadParameters) {
  const auto expect_rejected = [](wpg::MockPlateParams params, const std::string& field) {
    try {
      wpg::MockPlate plate(params);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const wpg::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  wpg::MockPlateParams p;
  p.chord_m = -1.0;
  expect_rejected(p, "chord_m");
  p = {};
  p.turbulence_intensity = 2.0;
  expect_rejected(p, "turbulence_intensity");
  p = {};
  p.servo_bandwidth_hz = 200.0;  // not resolved by one RK4 step per ms
  expect_rejected(p, "raise substeps");
  p.substeps = 4;
  EXPECT_NO_THROW(wpg::MockPlate{p});
  p = {};
  p.limits.max_period_s = 0.1;
  expect_rejected(p, "max_period_s");
  EXPECT_THROW(wpg::MockPlate().spin(std::nan("")), wpg::InvalidArgument);
}

// --- determinism and memory -----------------------------------------------------------------

TEST(MockPlate, IsDeterministicGivenItsSeed) {
  wpg::MockPlateParams params;
  params.seed = 7;
  wpg::MockPlate a(params), b(params);
  params.seed = 8;
  wpg::MockPlate c(params);
  const auto setpoints = stroke_setpoints(a, wpg::SymmetricStroke::sine());
  wpg::StrokeRecord ra, rb, rc;
  for (int trial = 0; trial < 3; ++trial) {
    run_ok(a, setpoints, 1.0, 1, 0, ra);
    run_ok(b, setpoints, 1.0, 1, 0, rb);
    run_ok(c, setpoints, 1.0, 1, 0, rc);
    EXPECT_EQ(ra.force_n, rb.force_n);
    EXPECT_EQ(ra.x_rad, rb.x_rad);
    EXPECT_EQ(ra.z_measured_m, rb.z_measured_m);
    EXPECT_EQ(a.truth().reward, b.truth().reward);
    EXPECT_NE(ra.force_n, rc.force_n);
  }
  // reset(seed) gives a fresh plate: the same bits as a new one.
  a.reset(7);
  wpg::MockPlateParams p7;
  p7.seed = 7;
  wpg::MockPlate fresh(p7);
  run_ok(a, setpoints, 1.0, 1, 0, ra);
  run_ok(fresh, setpoints, 1.0, 1, 0, rb);
  EXPECT_EQ(ra.force_n, rb.force_n);
}

TEST(MockPlate, ReusesTheRecordsStorage) {
  wpg::MockPlate plate;
  const auto setpoints = stroke_setpoints(plate, wpg::SymmetricStroke::sine());
  wpg::StrokeRecord record;
  run_ok(plate, setpoints, 1.0, 2, 1, record);
  const double* force = record.force_n.data();
  const double* x = record.x_rad.data();
  run_ok(plate, setpoints, 1.0, 2, 0, record);
  EXPECT_EQ(record.force_n.data(), force);
  EXPECT_EQ(record.x_rad.data(), x);
  EXPECT_EQ(record.size(), 2000);
  EXPECT_NO_THROW(record.validate());
  EXPECT_EQ(record.periods, 2);
  EXPECT_EQ(record.period_s, 1.0);
  EXPECT_NEAR(record.start_time_s, 3.0, 1e-9);  // the first run took 1 + 2 periods
}

TEST(MockPlate, ConsecutiveTrialsAreCoupledThroughTheRotation) {
  // Paper sec. 6.3: the same one-flap trial scores differently after a violent stroke than after
  // a gentle one, because the rotation carries over; settling periods remove the coupling.
  const Parameters probe = wpg::SymmetricStroke::triangle();
  const auto distance_after = [&](const Parameters& before, int settling) {
    wpg::MockPlate plate(noise_free());
    wpg::StrokeRecord record;
    run_ok(plate, stroke_setpoints(plate, before), 1.0, 1, 20, record);
    run_ok(plate, stroke_setpoints(plate, probe), 1.0, 1, settling, record);
    return plate.truth().distance_rad;
  };
  const double after_square = distance_after(wpg::SymmetricStroke::square(), 0);
  const double after_sine = distance_after(wpg::SymmetricStroke::sine(), 0);
  EXPECT_GT(after_square, 1.15 * after_sine);
  const double settled_square = distance_after(wpg::SymmetricStroke::square(), 12);
  const double settled_sine = distance_after(wpg::SymmetricStroke::sine(), 12);
  EXPECT_NEAR(settled_square / settled_sine, 1.0, 0.01);
}

// --- sensors --------------------------------------------------------------------------------

TEST(MockPlate, SensorsQuantiseAndTheLoadCellHasItsOffset) {
  wpg::MockPlateParams params;
  params.turbulence_intensity = 0.0;  // keeps the mean dynamic force at zero
  wpg::MockPlate plate(params);
  wpg::StrokeRecord record;
  run_ok(plate, stroke_setpoints(plate, wpg::SymmetricStroke::sine()), 1.0, 10, 10, record);
  for (wpg::Index i = 0; i < record.size(); i += 37) {
    const double zq = record.z_measured_m(i) / params.z_resolution_m;
    const double xq = record.x_rad(i) / params.x_resolution_rad;
    EXPECT_NEAR(zq, std::round(zq), 1e-6);
    EXPECT_NEAR(xq, std::round(xq), 1e-6);
  }
  // Over whole periods of a symmetric stroke in steady state the dynamic force averages to zero
  // (inertia: M times the change of velocity; drag: odd in zdot), leaving the offset.
  const double mean = record.force_n.mean();
  const double standard_error = params.force_noise_n / std::sqrt(double(record.size()));
  EXPECT_NEAR(mean, params.force_offset_n, 5.0 * standard_error + 2e-4);
}

TEST(MockPlate, InertialWorkMatchesTheServosClosedForm) {
  // In air without heave drag the only vertical force is M zddot, so E = 2 M (omega A |H|)^2 per
  // period for the steady response A |H| sin(...) of the servo with velocity feed-forward,
  // H(s) = (omega_n^2 + 2 zeta omega_n s) / (s^2 + 2 zeta omega_n s + omega_n^2).
  wpg::MockPlateParams params = noise_free();
  params.medium = wpg::Medium::air;
  params.heave_drag_coefficient = 0.0;
  params.added_mass_coefficient = 0.0;
  wpg::MockPlate plate(params);
  const double amplitude = 0.03, period = 0.5;
  wpg::StrokeRecord record;
  run_ok(plate, sine_setpoints(plate, amplitude, period), period, 4, 6, record);
  const double w = 2.0 * std::numbers::pi / period;
  const double wn = 2.0 * std::numbers::pi * params.servo_bandwidth_hz;
  const std::complex<double> s(0.0, w);
  const double gain = std::abs((wn * wn + 2.0 * params.servo_damping * wn * s) /
                               (s * s + 2.0 * params.servo_damping * wn * s + wn * wn));
  const double mass = plate.info().plate_mass_kg;
  const double expected = 4 * 2.0 * mass * std::pow(w * amplitude * gain, 2);
  EXPECT_NEAR(plate.truth().energy_j / expected, 1.0, 2e-3);
}

// --- the physics claims (docs/mock-plate.md) ------------------------------------------------

TEST(MockPlate, ForwardSpeedIsLinearInFrequencyAboveTheOnset) {
  // Paper Fig. 8: sine strokes of fixed amplitude; steady speed averaged over 10 s.
  wpg::MockPlate plate;
  wpg::StrokeRecord record;
  std::vector<double> frequency, speed;
  for (int samples : {2500, 2000, 1600, 1250, 1000, 800, 600, 500}) {
    const double period = samples / 1000.0;
    const auto setpoints = sine_setpoints(plate, 0.03, period);
    run_ok(plate, setpoints, period, static_cast<int>(10.0 / period),
           static_cast<int>(15.0 / period), record);
    frequency.push_back(1.0 / period);
    speed.push_back(plate.truth().mean_angular_speed_rad_s);
  }
  EXPECT_GE(r_squared(frequency, speed), 0.99);
  // Below the onset the plate barely turns: static bearing friction beats the thrust.
  wpg::MockPlate slow;
  run_ok(slow, sine_setpoints(slow, 0.03, 8.0), 8.0, 2, 2, record);
  EXPECT_LT(slow.truth().mean_angular_speed_rad_s, 0.02 * speed[4]);  // speed[4]: 1 Hz
}

/// Deceleration [rad/s^2] of the still plate spun to `speed`, from a quadratic fit to its
/// encoder angle over 0.2 s, as the paper's spin-down test measures it (Fig. 2).
double spin_down_deceleration(wpg::Medium medium, double speed) {
  wpg::MockPlateParams params;
  params.medium = medium;
  wpg::MockPlate plate(params);
  plate.spin(speed);
  wpg::StrokeRecord record;
  const std::vector<double> still(200, 0.0);
  const wpg::RigStatus status = plate.run(still, {.period_s = 0.2, .periods = 1}, record);
  EXPECT_TRUE(status.ok());
  Eigen::MatrixXd basis(record.size(), 3);
  for (wpg::Index i = 0; i < record.size(); ++i) {
    const double t = record.time(i) - record.time(0) - 0.1;  // centred on the window
    basis.row(i) << 1.0, t, t * t;
  }
  const Eigen::Vector3d fit = basis.colPivHouseholderQr().solve(record.x_rad);
  return -2.0 * fit(2);
}

TEST(MockPlate, FluidFrictionFarExceedsBearingFrictionAtOperatingSpeed) {
  // Operating speed: the steady rotation under the recorded optimum stroke.
  wpg::MockPlate plate(noise_free());
  wpg::StrokeRecord record;
  run_ok(plate, stroke_setpoints(plate, recorded("optimum").w), 1.0, 1, 15, record);
  const double speed = plate.truth().mean_angular_speed_rad_s;
  const double water = spin_down_deceleration(wpg::Medium::water, speed);
  const double air = spin_down_deceleration(wpg::Medium::air, speed);
  EXPECT_GE(water / air, 6.0);  // paper Fig. 2: "over six times"
  EXPECT_LE(water / air, 12.0);
  // In air only the bearing acts (air drag is ~1e-3 of water's): closed form (tau_c + b w) / I.
  const wpg::MockPlateParams p;
  const double inertia =
      plate.info().plate_mass_kg * (0.72 * 0.72 + 0.05 * 0.05) / 12.0 + p.hub_inertia_kg_m2;
  const double bearing = (p.bearing_coulomb_torque_n_m + p.bearing_viscous_n_m_s * speed) / inertia;
  EXPECT_NEAR(air / bearing, 1.0, 0.02);
}

TEST(MockPlate, TracksGentleStrokesCloselyAndViolentOnesWithLag) {
  // Paper sec. 2: errors "on the order of 5% of the waveform's amplitude" on violent motions.
  const auto max_error = [](const Parameters& w) {
    wpg::MockPlate plate(noise_free());
    wpg::StrokeRecord record;
    run_ok(plate, stroke_setpoints(plate, w), 1.0, 1, 2, record);
    return plate.truth().max_tracking_error_m / wpg::SymmetricStrokeParams{}.amplitude_m;
  };
  EXPECT_LT(max_error(wpg::SymmetricStroke::sine()), 0.015);
  const double square = max_error(wpg::SymmetricStroke::square());
  EXPECT_GT(square, 0.04);
  EXPECT_LT(square, 0.06);
}

TEST(MockPlate, OneFlapRewardsAreNoisyWithTheDocumentedSpread) {
  // docs/mock-plate.md: coefficient of variation ~0.11 for one-flap trials of the optimum.
  wpg::MockPlate plate;
  wpg::StrokeRecord record;
  const auto setpoints = stroke_setpoints(plate, recorded("optimum").w);
  run_ok(plate, setpoints, 1.0, 1, 10, record);
  const int n = 300;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    run_ok(plate, setpoints, 1.0, 1, 0, record);
    sum += plate.truth().reward;
    sum_sq += plate.truth().reward * plate.truth().reward;
  }
  const double mean = sum / n;
  const double cv = std::sqrt(sum_sq / n - mean * mean) / mean;
  EXPECT_GT(cv, 0.08);
  EXPECT_LT(cv, 0.14);
}

// --- the optimum (paper sec. 7) -------------------------------------------------------------

TEST(MockPlate, TriangleBeatsSineBeatsSquare) {
  const double square = steady_reward(wpg::SymmetricStroke::square());
  const double sine = steady_reward(wpg::SymmetricStroke::sine());
  const double triangle = steady_reward(wpg::SymmetricStroke::triangle());
  EXPECT_GT(triangle, sine);
  EXPECT_GT(sine, square);
}

TEST(MockPlate, RecordedOptimumIsATriangleLikeLocalMaximum) {
  const auto optimum = recorded("optimum");
  const double reward = steady_reward(optimum.w);
  EXPECT_NEAR(reward, optimum.reward, 1e-4 * optimum.reward);  // the CSV matches the model
  EXPECT_GT(reward, steady_reward(wpg::SymmetricStroke::triangle()));
  // Triangle-like: its knots are nearer the triangle's than the sine's.
  const Parameters w = optimum.w / optimum.w.maxCoeff();
  const Parameters triangle = wpg::SymmetricStroke::triangle();
  const Parameters sine = wpg::SymmetricStroke::sine();
  EXPECT_LT((w - triangle).norm(), 0.6 * (w - sine).norm());
  // A coordinate search (independent of the recording tool's Nelder-Mead) does not improve it.
  for (double step : {0.02, -0.02}) {
    for (int i = 0; i < 5; ++i) {
      Parameters probe = w;
      probe(i) += step;
      EXPECT_LT(steady_reward(probe), reward * (1.0 + 1e-4)) << "knot " << i << " step " << step;
    }
  }
}

TEST(MockPlate, CostOfTransportOnTheSensedRecordAgreesWithTheTruth) {
  wpg::MockPlate plate;
  wpg::CostOfTransport cot(
      {.plate_mass_kg = plate.info().plate_mass_kg, .lever_radius_m = plate.info().lever_radius_m});
  wpg::StrokeRecord record;
  const auto setpoints = stroke_setpoints(plate, recorded("optimum").w);
  run_ok(plate, setpoints, 1.0, 1, 10, record);
  double worst = 0.0;
  for (int i = 0; i < 20; ++i) {
    run_ok(plate, setpoints, 1.0, 1, 0, record);
    worst = std::max(worst, std::abs(cot.reward(record) / plate.truth().reward - 1.0));
  }
  EXPECT_LT(worst, 0.015);  // docs/mock-plate.md, "Sensors": measured 0.5 %
}

// --- faults ---------------------------------------------------------------------------------

TEST(MockPlate, FaultsAreValuesAndTheRigParksSafely) {
  wpg::MockPlateParams params;
  params.fault_probability = 1.0;
  wpg::MockPlate plate(params);
  wpg::StrokeRecord record;
  const auto setpoints = stroke_setpoints(plate, wpg::SymmetricStroke::sine());
  const wpg::RigStatus status = plate.run(setpoints, {.period_s = 1.0, .periods = 3}, record);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.fault().code, wpg::RigFaultCode::timeout);
  EXPECT_TRUE(status.fault().recoverable);
  EXPECT_LT(std::abs(plate.state().z_m), 1e-3);  // parked at z = 0
  EXPECT_LT(std::abs(plate.state().velocity_m_s), 0.01);

  wpg::MockPlateParams tight;
  tight.max_tracking_error_m = 1e-4;
  wpg::MockPlate strict(tight);
  const wpg::RigStatus tracking = strict.run(setpoints, {.period_s = 1.0, .periods = 1}, record);
  ASSERT_FALSE(tracking.ok());
  EXPECT_EQ(tracking.fault().code, wpg::RigFaultCode::tracking_error);
  EXPECT_STREQ(wpg::to_string(tracking.fault().code), "tracking_error");
  // Recoverable: after stop() the same trajectory runs again once the limit allows it.
  EXPECT_TRUE(strict.stop().ok());
}

TEST(MockPlate, SavedStateResumesBitForBit) {
  wpg::MockPlate plate;
  wpg::StrokeRecord record;
  const auto setpoints = stroke_setpoints(plate, wpg::SymmetricStroke::sine());
  run_ok(plate, setpoints, 1.0, 1, 3, record);
  std::stringstream state;
  plate.save(state);
  wpg::StrokeRecord straight, resumed;
  run_ok(plate, setpoints, 1.0, 2, 0, straight);
  wpg::MockPlate other;  // same parameters, different history
  run_ok(other, setpoints, 1.0, 1, 0, resumed);
  other.load(state);
  run_ok(other, setpoints, 1.0, 2, 0, resumed);
  EXPECT_EQ(straight.force_n, resumed.force_n);
  EXPECT_EQ(straight.x_rad, resumed.x_rad);
  EXPECT_EQ(straight.start_time_s, resumed.start_time_s);
  EXPECT_EQ(plate.truth().reward, other.truth().reward);

  std::stringstream corrupt("wpg.mock_plate 1\ntime_s oops\n");
  const wpg::MockPlateState before = other.state();
  EXPECT_THROW(other.load(corrupt), wpg::FormatError);
  EXPECT_EQ(other.state().time_s, before.time_s);
  std::stringstream foreign("wpg.weight_perturbation 1\n");
  EXPECT_THROW(other.load(foreign), wpg::FormatError);
}
