/// @file
/// @brief MockPlate: a reduced-order simulation of the heaving plate of paper sec. 2.
///
/// Every equation and constant is derived or sourced in docs/mock-plate.md.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/rig/mock_plate_params.hpp>
#include <wpg/rig/rig_interface.hpp>
#include <wpg/rig/stroke_record.hpp>

namespace wpg {

/// A simulated heaving plate that models RigInterface.
///
/// The heave z follows the commanded trajectory through a second-order servo; quasi-steady fluid
/// forces turn heaving into thrust that spins the plate about its centre against fluid drag and
/// bearing friction; encoders and a load cell sample the motion. The rotation (and the turbulent
/// state) carries over from one run to the next, as on the real rig (paper sec. 6.3). Given its
/// seed, it is deterministic. run() does not allocate once the record has the right size.
class MockPlate {
 public:
  /// Throws InvalidArgument if `params` are invalid.
  explicit MockPlate(MockPlateParams params = {}) : m_params(params) {
    m_params.validate();
    derive_constants();
    reset(m_params.seed);
  }

  const MockPlateParams& params() const noexcept { return m_params; }
  const RigInfo& info() const noexcept { return m_info; }
  const MockPlateState& state() const noexcept { return m_state; }
  /// Ground truth of the recorded periods of the last successful run.
  const MockPlateTruth& truth() const noexcept { return m_truth; }

  /// A fresh plate at rest at z = 0, clock at 0, with the engine reseeded (Gymnasium-style: seed
  /// once, then let the state evolve).
  void reset(std::uint64_t seed) {
    m_rng.seed(seed);
    m_state = {};
    m_held_z_m = 0.0;
    m_truth = {};
    m_step_count = 0;
    m_run.reset();
    // Start the turbulence in its stationary distribution.
    const auto xi = detail::standard_normal_pair(m_rng);
    m_xi_thrust = xi[0];
    m_xi_drag = xi[1];
    update_turbulent_coefficients();
  }

  /// Writes the plate's complete evolving state (motion, turbulence, clock, generator) as exact
  /// text, so that a checkpointed simulated run resumes bit for bit (Learner's CheckpointableRig).
  /// The parameters are not included: load() into a plate built with the same parameters.
  void save(std::ostream& os) const {
    os << "wpg.mock_plate 1\n";
    detail::write_scalar(os, "time_s", m_state.time_s);
    detail::write_scalar(os, "z_m", m_state.z_m);
    detail::write_scalar(os, "velocity_m_s", m_state.velocity_m_s);
    detail::write_scalar(os, "angle_rad", m_state.angle_rad);
    detail::write_scalar(os, "angular_speed_rad_s", m_state.angular_speed_rad_s);
    detail::write_scalar(os, "held_z_m", m_held_z_m);
    detail::write_scalar(os, "xi_thrust", m_xi_thrust);
    detail::write_scalar(os, "xi_drag", m_xi_drag);
    detail::write_scalar(os, "spare_noise", m_spare_noise);
    detail::write_count(os, "steps", m_step_count);
    os << "rng " << m_rng << '\n';
  }

  /// Restores a state written by save(). Throws FormatError on corrupt or foreign text, leaving
  /// the plate unchanged.
  void load(std::istream& is) {
    MockPlate next = *this;
    next.m_run.reset();
    if (detail::read_count_field(is, "wpg.mock_plate") != 1)
      throw FormatError("state: unsupported wpg.mock_plate version");
    next.m_state.time_s = detail::read_scalar(is, "time_s");
    next.m_state.z_m = detail::read_scalar(is, "z_m");
    next.m_state.velocity_m_s = detail::read_scalar(is, "velocity_m_s");
    next.m_state.angle_rad = detail::read_scalar(is, "angle_rad");
    next.m_state.angular_speed_rad_s = detail::read_scalar(is, "angular_speed_rad_s");
    next.m_held_z_m = detail::read_scalar(is, "held_z_m");
    next.m_xi_thrust = detail::read_scalar(is, "xi_thrust");
    next.m_xi_drag = detail::read_scalar(is, "xi_drag");
    next.m_spare_noise = detail::read_scalar(is, "spare_noise");
    next.m_step_count = detail::read_count_field(is, "steps");
    detail::expect_key(is, "rng");
    if (!(is >> next.m_rng))
      throw FormatError("state: wpg.mock_plate holds a corrupt generator state");
    const double fields[] = {next.m_state.time_s,
                             next.m_state.z_m,
                             next.m_state.velocity_m_s,
                             next.m_state.angle_rad,
                             next.m_state.angular_speed_rad_s,
                             next.m_held_z_m,
                             next.m_xi_thrust,
                             next.m_xi_drag,
                             next.m_spare_noise};
    for (double v : fields) {
      if (!std::isfinite(v))
        throw FormatError("state: wpg.mock_plate holds a non-finite value");
    }
    next.update_turbulent_coefficients();
    *this = next;
  }

  /// Sets the rotation speed, as an experimenter's hand does before a spin-down (paper Fig. 2).
  void spin(double angular_speed_rad_s) {
    detail::require_finite("MockPlate::spin", "angular_speed_rad_s", angular_speed_rad_s);
    m_state.angular_speed_rad_s = angular_speed_rad_s;
  }

  /// Plays `setpoints` (one period at the sample rate) for request.settling_periods, then records
  /// request.periods periods into `record`. Throws InvalidArgument (see check_trajectory()) before
  /// anything moves. A fault stops the plate and leaves `record` unspecified. The same as
  /// begin_run() and advance_run() to the last sample.
  RigStatus run(std::span<const double> setpoints, const RunRequest& request,
                StrokeRecord& record) {
    begin_run(setpoints, request, record);
    return advance_run(std::numeric_limits<std::size_t>::max());
  }

  /// Begins the run that run() plays, without playing any of it: checks the request as run() does
  /// (throws InvalidArgument before anything moves), sizes `record` and draws the run's injected
  /// fault. advance_run() then plays it piecewise, as a controller that streams its samples
  /// while it plays (RigEmulator) does. `setpoints` and `record` must outlive the run.
  void begin_run(std::span<const double> setpoints, const RunRequest& request,
                 StrokeRecord& record) {
    check_trajectory(m_info, setpoints, request, m_held_z_m);
    record.prepare(m_info.sample_rate_hz, request.period_s, request.periods);
    Run run{.setpoints = setpoints,
            .record = &record,
            .period_s = request.period_s,
            .periods = request.periods};
    run.total =
        setpoints.size() * static_cast<std::size_t>(request.settling_periods + request.periods);
    run.first_recorded = setpoints.size() * static_cast<std::size_t>(request.settling_periods);
    // An injected fault strikes at a uniformly drawn sample of the run.
    run.fault_at = run.total;
    if (m_params.fault_probability > 0.0 && detail::uniform01(m_rng) < m_params.fault_probability)
      run.fault_at =
          static_cast<std::size_t>(detail::uniform01(m_rng) * static_cast<double>(run.total));
    m_run = run;
  }

  /// True from begin_run() to the end of that run: its last sample, a fault, or stop().
  bool running() const noexcept { return m_run.has_value(); }

  /// Plays the next `steps` samples (settling ones first) of the run begun by begin_run(), at most
  /// to its end, and returns its fault if one struck (the plate then stops and parks, as run()
  /// does). After its last sample the run is over, and truth() describes it. Does nothing unless
  /// running().
  RigStatus advance_run(std::size_t steps) {
    if (!m_run)
      return {};
    Run& run = *m_run;
    const std::span<const double> setpoints = run.setpoints;
    StrokeRecord& record = *run.record;
    const std::size_t n = setpoints.size();
    const std::size_t end = run.next + std::min(steps, run.total - run.next);
    double energy = run.energy;
    double max_error = run.max_error;
    for (std::size_t i = run.next; i < end; ++i) {
      if (i == run.fault_at) {
        return fault_and_stop({RigFaultCode::timeout, true,
                               "MockPlate: injected fault (fault_probability = " +
                                   detail::to_text(m_params.fault_probability) + ")"});
      }
      const double command = setpoints[i % n];
      const double next_command = setpoints[(i + 1) % n];
      const double error = std::abs(command - m_state.z_m);
      if (error > m_params.max_tracking_error_m) {
        return fault_and_stop({RigFaultCode::tracking_error, true,
                               "MockPlate: |z_command - z| = " + detail::to_text(error) +
                                   " m exceeds max_tracking_error_m"});
      }
      if (i == run.first_recorded) {
        record.start_time_s = m_state.time_s;
        run.x_start = m_state.angle_rad;
      }
      const bool recording = i >= run.first_recorded;
      const double force = step(command, next_command, recording ? &energy : nullptr);
      if (recording) {
        const Index j = static_cast<Index>(i - run.first_recorded);
        record.z_command_m(j) = command;
        record.z_measured_m(j) = m_sensed_z_m;
        record.x_rad(j) = m_sensed_x_rad;
        record.force_n(j) = force;
        max_error = std::max(max_error, error);
      }
    }
    run.next = end;
    run.energy = energy;
    run.max_error = max_error;
    if (run.next == run.total)
      finish_run();
    return {};
  }

  /// Parks the heave at z = 0 with a half-cosine ramp of kParkTime_s (the rotation coasts on) and
  /// holds it there; a run in progress (running()) ends where the heave is. Never fails on the
  /// mock.
  RigStatus stop() {
    if (m_run) {
      m_run.reset();
      m_held_z_m = m_state.z_m;  // the actuator stops where it is, then parks
    }
    const double z0 = m_held_z_m;
    const auto steps =
        static_cast<std::size_t>(std::max(1L, std::lround(kParkTime_s * m_info.sample_rate_hz)));
    const auto ramp = [&](std::size_t i) {
      const double s = static_cast<double>(std::min(i, steps)) / static_cast<double>(steps);
      return z0 * 0.5 * (1.0 + std::cos(std::numbers::pi * s));
    };
    for (std::size_t i = 0; i < steps; ++i)
      step(ramp(i), ramp(i + 1), nullptr);
    m_held_z_m = 0.0;
    return {};
  }

 private:
  static constexpr double kParkTime_s = 0.5;
  static constexpr int kTurbulenceStride = 10;

  /// Density [kg/m^3] and kinematic viscosity [m^2/s] of the medium at 20 C.
  struct Fluid {
    double density;
    double viscosity;
  };
  static constexpr Fluid fluid(Medium medium) noexcept {
    return medium == Medium::water ? Fluid{998.2, 1.004e-6} : Fluid{1.204, 1.516e-5};
  }

  void derive_constants() {
    const MockPlateParams& p = m_params;
    const Fluid f = fluid(p.medium);
    const double half = 0.5 * p.length_m;
    m_plate_mass_kg = p.plate_density_kg_m3 * p.length_m * p.chord_m * p.thickness_m;
    m_heave_mass_kg = m_plate_mass_kg + p.added_mass_coefficient * f.density * std::numbers::pi *
                                            p.chord_m * p.chord_m / 4.0 * p.length_m;
    m_inertia_kg_m2 = m_plate_mass_kg * (p.length_m * p.length_m + p.chord_m * p.chord_m) / 12.0 +
                      p.hub_inertia_kg_m2;
    m_heave_drag = 0.5 * f.density * p.heave_drag_coefficient * p.chord_m * p.length_m;
    m_gyration_radius_sq = p.length_m * p.length_m / 12.0;
    m_thrust = 0.5 * f.density * p.thrust_coefficient * p.chord_m * half * half;
    m_form_drag =
        0.25 * f.density * p.edge_drag_coefficient * p.thickness_m * half * half * half * half;
    // Laminar skin friction (Blasius) on both faces of both half-plates.
    m_skin_drag =
        4.0 * 0.664 * f.density * std::sqrt(f.viscosity * p.chord_m) * std::pow(half, 3.5) / 3.5;
    const double omega_n = 2.0 * std::numbers::pi * p.servo_bandwidth_hz;
    m_kp = omega_n * omega_n;
    m_kd = 2.0 * p.servo_damping * omega_n;
    m_inv_inertia = 1.0 / m_inertia_kg_m2;
    m_inv_smoothing = 1.0 / p.bearing_smoothing_rad_s;
    m_h = 1.0 / (p.sample_rate_hz * p.substeps);
    m_ou_decay = std::exp(-kTurbulenceStride / (p.sample_rate_hz * p.turbulence_time_s));
    m_ou_kick = std::sqrt(1.0 - m_ou_decay * m_ou_decay);

    m_info.sample_rate_hz = p.sample_rate_hz;
    m_info.plate_mass_kg = m_plate_mass_kg;
    m_info.lever_radius_m = half;  // the tip radius L/2: metres travelled per radian
    m_info.limits = p.limits;
  }

  /// Time derivatives of (z, zdot, x, Omega, E) and the load-cell force, at command c with
  /// slope cdot, under the current turbulence.
  struct Rates {
    double z, v, x, omega, energy, force;
  };
  Rates rates(double c, double cdot, double z, double v, double omega) const noexcept {
    const double a = m_kp * (c - z) + m_kd * (cdot - v);
    // Quadratic drag on the relative flow: heave v plus forward speed at the span's RMS radius.
    const double relative_speed = std::sqrt(v * v + m_gyration_radius_sq * omega * omega);
    const double force = m_heave_mass_kg * a + m_drag_now * relative_speed * v;
    const double abs_omega = std::abs(omega);
    const double torque =
        m_thrust_now * v * v - m_form_drag * omega * abs_omega -
        m_skin_drag * omega * std::sqrt(abs_omega) -
        m_params.bearing_coulomb_torque_n_m * std::clamp(omega * m_inv_smoothing, -1.0, 1.0) -
        m_params.bearing_viscous_n_m_s * omega;
    return {v, a, omega, torque * m_inv_inertia, std::abs(force * v), force};
  }

  /// The turbulent heave-drag and thrust coefficients of the current state (paper sec. 6.3).
  void update_turbulent_coefficients() noexcept {
    const double sigma = m_params.turbulence_intensity * m_params.noise_scale;
    m_drag_now = m_heave_drag * (1.0 + sigma * m_xi_drag);
    m_thrust_now = m_thrust * (1.0 + sigma * m_xi_thrust);
  }

  /// Advances one sample interval with the command ramping linearly from c0 to c1; adds the
  /// heave work to *energy if given. Updates the sensed values and returns the sensed force at
  /// the start of the interval.
  double step(double c0, double c1, double* energy) noexcept {
    MockPlateState& s = m_state;
    m_sensed_z_m = m_params.z_resolution_m * std::round(s.z_m / m_params.z_resolution_m);
    m_sensed_x_rad =
        m_params.x_resolution_rad * std::round(s.angle_rad / m_params.x_resolution_rad);
    const double cdot = (c1 - c0) * m_params.sample_rate_hz;
    double force = 0.0;
    for (int k = 0; k < m_params.substeps; ++k) {
      const double h = m_h;
      const double c = c0 + cdot * h * k;
      const Rates k1 = rates(c, cdot, s.z_m, s.velocity_m_s, s.angular_speed_rad_s);
      if (k == 0)
        force = k1.force;
      const Rates k2 =
          rates(c + 0.5 * h * cdot, cdot, s.z_m + 0.5 * h * k1.z, s.velocity_m_s + 0.5 * h * k1.v,
                s.angular_speed_rad_s + 0.5 * h * k1.omega);
      const Rates k3 =
          rates(c + 0.5 * h * cdot, cdot, s.z_m + 0.5 * h * k2.z, s.velocity_m_s + 0.5 * h * k2.v,
                s.angular_speed_rad_s + 0.5 * h * k2.omega);
      const Rates k4 = rates(c + h * cdot, cdot, s.z_m + h * k3.z, s.velocity_m_s + h * k3.v,
                             s.angular_speed_rad_s + h * k3.omega);
      const auto avg = [h](double a1, double a2, double a3, double a4) {
        return h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
      };
      s.z_m += avg(k1.z, k2.z, k3.z, k4.z);
      s.velocity_m_s += avg(k1.v, k2.v, k3.v, k4.v);
      s.angle_rad += avg(k1.x, k2.x, k3.x, k4.x);
      s.angular_speed_rad_s += avg(k1.omega, k2.omega, k3.omega, k4.omega);
      if (energy != nullptr)
        *energy += avg(k1.energy, k2.energy, k3.energy, k4.energy);
    }
    s.time_s += 1.0 / m_params.sample_rate_hz;
    // Turbulence: Ornstein-Uhlenbeck, updated exactly every kTurbulenceStride samples (its
    // correlation time is far longer). Load-cell noise: one normal pair serves two samples.
    if (m_step_count % kTurbulenceStride == 0 &&
        m_params.turbulence_intensity * m_params.noise_scale > 0.0) {
      const auto xi = detail::standard_normal_pair(m_rng);
      m_xi_thrust = m_ou_decay * m_xi_thrust + m_ou_kick * xi[0];
      m_xi_drag = m_ou_decay * m_xi_drag + m_ou_kick * xi[1];
      update_turbulent_coefficients();
    }
    double noise = 0.0;
    if (m_params.force_noise_n * m_params.noise_scale > 0.0) {
      if (m_step_count % 2 == 0) {
        const auto pair = detail::standard_normal_pair(m_rng);
        noise = pair[0];
        m_spare_noise = pair[1];
      } else {
        noise = m_spare_noise;
      }
    }
    ++m_step_count;
    return force + m_params.force_offset_n + m_params.force_noise_n * m_params.noise_scale * noise;
  }

  /// Ends the run in progress with `fault`: the plate stops and parks.
  RigStatus fault_and_stop(RigFault fault) {
    (void)stop();
    return fault;
  }

  /// The end of a run after its last sample: the heave is held at the trajectory's start, and
  /// truth() describes the run.
  void finish_run() {
    const Run& run = *m_run;
    m_held_z_m = run.setpoints[0];
    const double distance = m_state.angle_rad - run.x_start;
    m_truth.energy_j = run.energy;
    m_truth.distance_rad = distance;
    m_truth.mean_angular_speed_rad_s = distance / (run.period_s * run.periods);
    m_truth.max_tracking_error_m = run.max_error;
    const double weight = m_plate_mass_kg * kStandardGravity;
    const double travel = m_info.lever_radius_m * distance;
    m_truth.cost_of_transport = wpg::cost_of_transport(run.energy, weight, travel);
    m_truth.reward = run.energy > 0.0 ? transport_reward(run.energy, weight, travel) : 0.0;
    m_run.reset();
  }

  /// A run from begin_run() to its end: where it is, and what finish_run() needs.
  struct Run {
    std::span<const double> setpoints;
    StrokeRecord* record = nullptr;
    double period_s = 0.0;
    int periods = 0;
    std::size_t total = 0, first_recorded = 0, fault_at = 0;
    std::size_t next = 0;  ///< the next sample to play
    double energy = 0.0, x_start = 0.0, max_error = 0.0;
  };

  MockPlateParams m_params;
  RigInfo m_info{};
  Rng m_rng;
  MockPlateState m_state{};
  MockPlateTruth m_truth{};
  double m_held_z_m = 0.0;
  double m_sensed_z_m = 0.0;
  double m_sensed_x_rad = 0.0;
  double m_xi_thrust = 0.0;
  double m_xi_drag = 0.0;
  double m_spare_noise = 0.0;
  std::uint64_t m_step_count = 0;
  std::optional<Run> m_run;
  // Derived constants (docs/mock-plate.md, "Equations").
  double m_plate_mass_kg = 0.0;
  double m_heave_mass_kg = 0.0;
  double m_inertia_kg_m2 = 0.0;
  double m_heave_drag = 0.0;
  double m_gyration_radius_sq = 0.0;
  double m_thrust = 0.0;
  double m_form_drag = 0.0;
  double m_skin_drag = 0.0;
  double m_kp = 0.0;  // servo gains omega_n^2 and 2 zeta omega_n
  double m_kd = 0.0;
  double m_inv_inertia = 0.0;
  double m_inv_smoothing = 0.0;
  double m_drag_now = 0.0;  // heave-drag and thrust factors under the current turbulence
  double m_thrust_now = 0.0;
  double m_h = 0.0;
  double m_ou_decay = 0.0;
  double m_ou_kick = 0.0;
};

static_assert(RigInterface<MockPlate>);

/// The ground truth of one period of the waveform `z` (a callable t [s] -> z [m] of period
/// `period_s`) played on a fresh plate with `params` after `settling_periods` periods from rest:
/// the steady-state reward of a stroke. Empty if the plate faulted; throws InvalidArgument (see
/// check_trajectory()) for a stroke beyond the rig's limits.
template <class Waveform>
std::optional<MockPlateTruth> steady_state_truth(const MockPlateParams& params, const Waveform& z,
                                                 double period_s, int settling_periods = 15) {
  MockPlate plate(params);
  std::vector<double> setpoints;
  sample_trajectory(z, period_s, plate.info(), setpoints);
  StrokeRecord record;
  const RunRequest request{
      .period_s = period_s, .periods = 1, .settling_periods = settling_periods};
  if (!plate.run(setpoints, request, record))
    return std::nullopt;
  return plate.truth();
}

}  // namespace wpg
