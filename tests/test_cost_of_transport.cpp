// CostOfTransport against closed forms on known signals, with and without encoder quantisation
// and load-cell noise; zero and backward travel; no energy; bad input; no allocation once warm.
#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "compile with EIGEN_RUNTIME_NO_MALLOC (tests/CMakeLists.txt defines it for wpg_tests)"
#endif
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/allocation_counter.hpp"
#include "support/error_message.hpp"
#include <wpg/core/random.hpp>
#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/rig/mock_plate.hpp>

namespace {

using wpg::CostOfTransport;
using wpg::CostOfTransportParams;
using wpg::CostOfTransportStatus;
using wpg::Index;
using wpg::StrokeRecord;
using wpg::TareMode;
using wpg::testing::invalid_argument_message;
constexpr double kPi = std::numbers::pi;

using Signal = std::function<double(double)>;

// A uniformly sampled record of `periods` periods of T seconds at fs: n = periods T fs samples,
// the last one a sample interval before the end, as a rig records them.
StrokeRecord make_record(double fs, double period_s, int periods, const Signal& z, const Signal& x,
                         const Signal& force) {
  StrokeRecord r;
  r.sample_rate_hz = fs;
  r.period_s = period_s;
  r.periods = periods;
  r.resize(static_cast<Index>(std::llround(periods * period_s * fs)));
  for (Index i = 0; i < r.size(); ++i) {
    const double t = r.time(i);
    r.z_command_m(i) = z(t);
    r.z_measured_m(i) = z(t);
    r.x_rad(i) = x(t);
    r.force_n(i) = force(t);
  }
  return r;
}

// The viscous test signal: z = A sin(w t), F = c ż + F0, x = Omega t (+ a wobble that does not
// change the travel over whole periods).
struct Viscous {
  double amplitude_m = 0.05;
  double period_s = 1.0;
  double damping_n_s_m = 5.0;
  double static_force_n = 4.0;
  double speed_rad_s = 1.5;
  double omega() const { return 2.0 * kPi / period_s; }
  Signal z() const {
    return [*this](double t) { return amplitude_m * std::sin(omega() * t); };
  }
  Signal x() const {
    return [*this](double t) { return speed_rad_s * t + 0.1 * std::sin(omega() * t); };
  }
  Signal force() const {
    return [*this](double t) {
      return damping_n_s_m * amplitude_m * omega() * std::cos(omega() * t) + static_force_n;
    };
  }
  // ∫_T c ż² dt = c A² w² T / 2.
  double energy_per_period() const {
    return damping_n_s_m * amplitude_m * amplitude_m * omega() * omega() * period_s / 2.0;
  }
};

TEST(CostOfTransport, ViscousLoadMatchesTheClosedForm) {
  const Viscous v;
  const CostOfTransportParams params{.settling_periods = 1};
  CostOfTransport cot(params);
  const StrokeRecord record = make_record(1000.0, 1.0, 3, v.z(), v.x(), v.force());
  const auto& b = cot.evaluate(record);
  ASSERT_EQ(b.status, CostOfTransportStatus::ok);
  EXPECT_EQ(b.window.periods, 2);
  EXPECT_NEAR(b.window.start_s, 1.0, 1e-12);
  const double energy = 2.0 * v.energy_per_period();
  const double distance = params.lever_radius_m * v.speed_rad_s * 2.0;
  const double weight = params.plate_mass_kg * params.gravity_m_s2;
  EXPECT_NEAR(b.energy_j / energy, 1.0, 1e-3);
  EXPECT_NEAR(b.distance_m / distance, 1.0, 1e-3);
  EXPECT_NEAR(b.reward() / (weight * distance / energy), 1.0, 1e-3);
  EXPECT_NEAR(b.cost() * b.reward(), 1.0, 1e-12);
  EXPECT_NEAR(cot.reward(record), b.reward(), 0.0);
  // The tare found the static force, and the per-period values add up.
  EXPECT_NEAR(b.tare_force_n, v.static_force_n, 1e-5);
  for (Index k = 0; k < 2; ++k) {
    EXPECT_NEAR(b.period_energy_j(k) / v.energy_per_period(), 1.0, 1e-3) << k;
    EXPECT_NEAR(b.period_distance_m(k) / (distance / 2.0), 1.0, 1e-3) << k;
  }
  EXPECT_NEAR(b.period_energy_j.sum(), b.energy_j, 1e-12);
  EXPECT_NEAR(b.period_distance_m.sum(), b.distance_m, 1e-12);
}

TEST(CostOfTransport, OneFlapRecordOfTfsSamplesMatchesTheClosedForm) {
  // The paper's one-flap trial: 1000 samples of one 1 s period, nothing discarded, so the
  // filter's ends and the periodic closing segment are inside the integral.
  const Viscous v;
  CostOfTransport cot;
  const auto& b = cot.evaluate(make_record(1000.0, 1.0, 1, v.z(), v.x(), v.force()));
  EXPECT_EQ(b.window.periods, 1);
  EXPECT_NEAR(b.energy_j / v.energy_per_period(), 1.0, 1e-3);
  EXPECT_NEAR(b.distance_m / (0.36 * v.speed_rad_s), 1.0, 1e-3);
}

TEST(CostOfTransport, WithoutStaticForceTheTareChangesNothing) {
  Viscous v;
  v.static_force_n = 0.0;
  const StrokeRecord record = make_record(1000.0, 1.0, 2, v.z(), v.x(), v.force());
  CostOfTransport none({.tare = TareMode::none});
  CostOfTransport mean({.tare = TareMode::mean_over_periods});
  const double e_none = none.evaluate(record).energy_j;
  EXPECT_NEAR(e_none / (2.0 * v.energy_per_period()), 1.0, 1e-3);
  EXPECT_NEAR(mean.evaluate(record).energy_j / e_none, 1.0, 1e-9);
  // With a static force and no tare, |(c ż + F0) ż| counts the static load's work too.
  v.static_force_n = 4.0;
  const StrokeRecord loaded = make_record(1000.0, 1.0, 2, v.z(), v.x(), v.force());
  EXPECT_GT(none.evaluate(loaded).energy_j, 1.5 * e_none);
  EXPECT_NEAR(mean.evaluate(loaded).energy_j / e_none, 1.0, 1e-6);
}

TEST(CostOfTransport, NonUniformTimesAndNonIntegerSamplesPerPeriod) {
  // T = 0.9973 s (997.3 samples per period) and times jittered by +-0.5 % of the interval:
  // period boundaries fall between samples and are interpolated.
  Viscous v;
  v.period_s = 0.9973;
  StrokeRecord r = make_record(1000.0, v.period_s, 3, v.z(), v.x(), v.force());
  r.time_s.resize(r.size());
  for (Index i = 0; i < r.size(); ++i) {
    const double t =
        0.2 + (static_cast<double>(i) + 0.005 * std::sin(0.37 * static_cast<double>(i))) / 1000.0;
    r.time_s(i) = t;
    r.z_measured_m(i) = v.z()(t);
    r.z_command_m(i) = v.z()(t);
    r.x_rad(i) = v.x()(t);
    r.force_n(i) = v.force()(t);
  }
  CostOfTransport cot({.settling_periods = 1});
  const auto& b = cot.evaluate(r);
  // 2992 samples (2.992 s) after settling one period: two whole periods fit.
  EXPECT_EQ(b.window.periods, 2);
  EXPECT_NEAR(b.window.start_s, 0.2 + v.period_s, 1e-12);
  EXPECT_NEAR(b.energy_j / (2.0 * v.energy_per_period()), 1.0, 1e-3);
  EXPECT_NEAR(b.distance_m / (0.36 * v.speed_rad_s * 2.0 * v.period_s), 1.0, 1e-3);
}

TEST(CostOfTransport, PureInertialForceMatchesTheClosedForm) {
  // F = m z̈ on z = A sin(w t): ∫_T |m z̈ ż| dt = 2 m (2 pi A / T)^2 per period.
  const double amplitude = 0.05;
  const double period = 0.8;
  const double mass = 0.9;  // plate plus added mass [kg]
  const double w = 2.0 * kPi / period;
  const auto z = [=](double t) { return amplitude * std::sin(w * t); };
  const auto x = [](double t) { return 2.0 * t; };
  const auto force = [=](double t) { return -mass * amplitude * w * w * std::sin(w * t); };
  const double truth = 2.0 * mass * std::pow(2.0 * kPi * amplitude / period, 2);
  for (TareMode tare : {TareMode::none, TareMode::mean_over_periods}) {
    CostOfTransport cot({.settling_periods = 1, .tare = tare});
    const auto& b = cot.evaluate(make_record(1000.0, period, 4, z, x, force));
    ASSERT_EQ(b.window.periods, 3);
    for (Index k = 0; k < 3; ++k)
      EXPECT_NEAR(b.period_energy_j(k) / truth, 1.0, 1e-3) << k;
  }
}

// Encoder quantisation (a random zero offset per trial) and Gaussian load-cell noise.
struct Sensors {
  double z_quantum_m = 1e-5;                // 10 um linear encoder
  double x_quantum_rad = 2.0 * kPi / 4096;  // 4096-count rotary encoder
  double force_noise_n = 0.05;              // load-cell noise, rms
};

void measure(StrokeRecord& r, const Sensors& s, wpg::Rng& rng) {
  const double z_offset = wpg::detail::uniform01(rng) * s.z_quantum_m;
  const double x_offset = wpg::detail::uniform01(rng) * s.x_quantum_rad;
  for (Index i = 0; i < r.size(); ++i) {
    r.z_measured_m(i) = s.z_quantum_m * std::round((r.z_measured_m(i) + z_offset) / s.z_quantum_m);
    r.x_rad(i) = s.x_quantum_rad * std::round((r.x_rad(i) + x_offset) / s.x_quantum_rad);
    r.force_n(i) += s.force_noise_n * wpg::detail::standard_normal_pair(rng)[0];
  }
}

TEST(CostOfTransport, QuantisedNoisyOneFlapTrialsStayWithinTheDocumentedTolerance) {
  // Documented tolerance (docs/reward.md): 1 % on energy, distance and reward for one-flap
  // trials at 1 kHz with these sensors (the energy error has a standard deviation of about
  // 0.15 %, the distance about 0.06 %). Without noise the same record is within 0.1 %.
  Viscous v;
  v.static_force_n = 5.0;
  const StrokeRecord clean = make_record(1000.0, 1.0, 1, v.z(), v.x(), v.force());
  const double energy = v.energy_per_period();
  const double distance = 0.36 * v.speed_rad_s;
  const double reward = 0.515 * 9.80665 * distance / energy;
  CostOfTransport cot;
  wpg::Rng rng(20260313);
  const int trials = 40;
  double sum = 0.0;
  double sum_sq = 0.0;
  StrokeRecord r = clean;
  for (int trial = 0; trial < trials; ++trial) {
    r = clean;
    measure(r, Sensors{}, rng);
    const auto& b = cot.evaluate(r);
    EXPECT_NEAR(b.energy_j / energy, 1.0, 0.01) << trial;
    EXPECT_NEAR(b.distance_m / distance, 1.0, 0.01) << trial;
    const double relative = b.reward() / reward - 1.0;
    EXPECT_LT(std::abs(relative), 0.01) << trial;
    sum += relative;
    sum_sq += relative * relative;
  }
  // And the reward is unbiased: its mean error is within 5 standard errors of 0.
  const double mean = sum / trials;
  const double se = std::sqrt((sum_sq / trials - mean * mean) / (trials - 1));
  EXPECT_LT(std::abs(mean), 5.0 * se + 1e-4);
}

TEST(CostOfTransport, AgreesWithMockPlateGroundTruth) {
  // MockPlate integrates |F_z ż| and the rotation inside its model, free of sensor noise; the
  // reward from its sensed record must match that truth within the documented 1 %.
  wpg::MockPlate plate;
  const wpg::RigInfo& info = plate.info();
  std::vector<double> setpoints(1000);
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    setpoints[i] = 0.03 * std::sin(2.0 * kPi * static_cast<double>(i) / 1000.0);
  }
  CostOfTransport cot({.plate_mass_kg = info.plate_mass_kg, .lever_radius_m = info.lever_radius_m});
  StrokeRecord record;
  for (int run = 0; run < 4; ++run) {
    const wpg::RunRequest request{
        .period_s = 1.0, .periods = run < 2 ? 1 : 3, .settling_periods = run == 0 ? 10 : 0};
    ASSERT_TRUE(plate.run(setpoints, request, record).ok()) << run;
    const wpg::MockPlateTruth& truth = plate.truth();
    const auto& b = cot.evaluate(record);
    EXPECT_NEAR(b.energy_j / truth.energy_j, 1.0, 0.01) << run;
    EXPECT_NEAR(b.distance_m / (info.lever_radius_m * truth.distance_rad), 1.0, 0.01) << run;
    EXPECT_NEAR(b.reward() / truth.reward, 1.0, 0.01) << run;
  }
}

TEST(CostOfTransport, ZeroTravelGivesZeroRewardAndBackwardTravelANegativeOne) {
  const Viscous v;
  CostOfTransport cot;
  const auto& still = cot.evaluate(make_record(
      1000.0, 1.0, 1, v.z(), [](double) { return 0.0; }, v.force()));
  EXPECT_EQ(still.status, CostOfTransportStatus::ok);
  EXPECT_EQ(still.reward(), 0.0);
  EXPECT_EQ(still.cost(), std::numeric_limits<double>::infinity());
  const double forward = cot.reward(make_record(1000.0, 1.0, 1, v.z(), v.x(), v.force()));
  const double backward = cot.reward(make_record(
      1000.0, 1.0, 1, v.z(), [&](double t) { return -v.x()(t); }, v.force()));
  EXPECT_GT(forward, 0.0);
  EXPECT_NEAR(backward, -forward, 1e-9 * forward);
  EXPECT_LT(cot.breakdown().cost(), 0.0);
  EXPECT_TRUE(std::isfinite(cot.breakdown().cost()));
}

TEST(CostOfTransport, NoEnergyIsAValueNotAnError) {
  // The plate did not heave: the force is its weight and z is constant.
  CostOfTransport cot;
  const auto& b = cot.evaluate(make_record(
      1000.0, 1.0, 1, [](double) { return 0.01; }, [](double t) { return 0.2 * t; },
      [](double) { return 5.05; }));
  EXPECT_EQ(b.status, CostOfTransportStatus::no_energy);
  EXPECT_LE(b.energy_j, 1e-9);
  EXPECT_EQ(b.reward(), 0.0);
  EXPECT_TRUE(std::isnan(b.cost()));
}

TEST(CostOfTransport, SettlingPeriodsAreDiscarded) {
  // A start-up transient in the first period (twice the damping) is not integrated.
  const Viscous v;
  const Signal force = [&](double t) { return (t < 1.0 ? 2.0 : 1.0) * (v.force()(t) - 4.0) + 4.0; };
  const StrokeRecord r = make_record(1000.0, 1.0, 3, v.z(), v.x(), force);
  CostOfTransport all;
  CostOfTransport settled({.settling_periods = 1});
  const auto& b_all = all.evaluate(r);
  EXPECT_EQ(b_all.window.periods, 3);
  EXPECT_NEAR(b_all.period_energy_j(0) / (2.0 * v.energy_per_period()), 1.0, 0.02);
  const auto& b = settled.evaluate(r);
  EXPECT_EQ(b.window.periods, 2);
  EXPECT_NEAR(b.energy_j / (2.0 * v.energy_per_period()), 1.0, 0.01);
}

TEST(CostOfTransport, MalformedRecordsGiveClearErrors) {
  const Viscous v;
  const StrokeRecord good = make_record(1000.0, 1.0, 2, v.z(), v.x(), v.force());
  CostOfTransport cot;

  StrokeRecord nan_sample = good;
  nan_sample.force_n(17) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(invalid_argument_message([&] { cot.evaluate(nan_sample); }),
            "StrokeRecord: force_n[17] must be finite (got nan)");

  StrokeRecord mismatched = good;
  mismatched.x_rad.resize(1999);
  EXPECT_EQ(invalid_argument_message([&] { cot.evaluate(mismatched); }),
            "StrokeRecord: x_rad length must be equal to z_measured_m's length 2000 (got 1999)");

  StrokeRecord short_record = good;
  short_record.periods = 3;
  EXPECT_EQ(invalid_argument_message([&] { cot.evaluate(short_record); }),
            "StrokeRecord: duration must be at least periods * period_s = 3 s; record more "
            "samples or lower `periods` (got 2)");
  CostOfTransport settling({.settling_periods = 2});
  EXPECT_EQ(invalid_argument_message([&] { settling.evaluate(good); }),
            "CostOfTransport: record duration must be at least (settling_periods + 1) * "
            "period_s = 3 s; record more periods or lower settling_periods (got 2)");

  StrokeRecord non_monotone = good;
  non_monotone.time_s.resize(good.size());
  for (Index i = 0; i < good.size(); ++i)
    non_monotone.time_s(i) = good.time(i);
  // 101/1024 s: exactly representable, so the message reads the same in any number format.
  non_monotone.time_s(99) = 0.0986328125;
  non_monotone.time_s(100) = 0.0986328125;
  EXPECT_EQ(invalid_argument_message([&] { cot.evaluate(non_monotone); }),
            "StrokeRecord: time_s[100] must be > time_s[99] = 0.0986328125 (got 0.0986328125)");

  StrokeRecord irregular = good;
  irregular.time_s.resize(good.size());
  for (Index i = 0; i < good.size(); ++i)
    irregular.time_s(i) = good.time(i);
  irregular.time_s(500) += 0.0004;  // 40 % of the interval
  EXPECT_EQ(invalid_argument_message([&] { cot.evaluate(irregular); }),
            "CostOfTransport: time_s[500] - time_s[499] must be within 1% of 1 / sample_rate_hz = "
            "0.001 s: the low-pass needs uniform sampling; resample the record, or set "
            "lowpass_cutoff_hz = 0 (got 0.0013999999999999568)");
  CostOfTransport unfiltered({.lowpass_cutoff_hz = 0.0});
  EXPECT_EQ(unfiltered.evaluate(irregular).status, CostOfTransportStatus::ok);

  StrokeRecord slow = good;
  slow.sample_rate_hz = 30.0;
  slow.period_s = 2000.0 / 30.0 / 2.0;
  EXPECT_EQ(invalid_argument_message([&] { cot.evaluate(slow); }),
            "CostOfTransport: lowpass_cutoff_hz must be < sample_rate_hz / 2 = 15 Hz of the "
            "record; lower it, or set 0 to disable filtering (got 20)");
}

TEST(CostOfTransport, BadParametersGiveClearErrors) {
  EXPECT_EQ(invalid_argument_message([] { CostOfTransport({.plate_mass_kg = 0.0}); }),
            "CostOfTransport: plate_mass_kg must be finite and > 0 (got 0)");
  EXPECT_EQ(invalid_argument_message([] { CostOfTransport({.lever_radius_m = -0.5}); }),
            "CostOfTransport: lever_radius_m must be finite and > 0 (got -0.5)");
  EXPECT_EQ(invalid_argument_message([] { CostOfTransport({.lowpass_cutoff_hz = -1.0}); }),
            "CostOfTransport: lowpass_cutoff_hz must be finite and >= 0 (got -1)");
  EXPECT_EQ(invalid_argument_message([] { CostOfTransport({.lowpass_order = 9}); }),
            "CostOfTransport: lowpass_order must be in [1, 8] (got 9)");
  EXPECT_EQ(invalid_argument_message([] { CostOfTransport({.settling_periods = -1}); }),
            "CostOfTransport: settling_periods must be >= 0 (got -1)");
}

TEST(CostOfTransport, DoesNotAllocateOnceWarmedUp) {
  const Viscous v;
  StrokeRecord r = make_record(1000.0, 1.0, 2, v.z(), v.x(), v.force());
  CostOfTransport cot({.settling_periods = 1});
  const double first = cot.reward(r);
  r.force_n *= 1.01;
  const long before = wpg::testing::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);  // an Eigen allocation would assert
  const double second = cot.reward(r);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(wpg::testing::allocation_count() - before, 0);
  EXPECT_NE(first, second);
}

}  // namespace
