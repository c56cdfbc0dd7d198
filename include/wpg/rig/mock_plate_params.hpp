/// @file
/// @brief The parameters of MockPlate, its state and its ground truth.
///
/// Every default is sourced or calibrated in docs/mock-plate.md.
#pragma once

#include <cstdint>
#include <numbers>

#include <wpg/core/error.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg {

/// The fluid the plate runs in.
enum class Medium {
  water,  ///< fresh water at 20 C: the rig's working fluid
  air,    ///< air at 20 C: the bearing-friction reference of the spin-down test (paper Fig. 2)
};

/// Parameters of MockPlate. Every default is sourced or calibrated in docs/mock-plate.md.
struct MockPlateParams {
  /// Seed of the plate's own random engine (turbulence, load-cell noise, injected faults).
  std::uint64_t seed = 0x5eed;
  /// Fluid around the plate.
  Medium medium = Medium::water;

  // --- plate (paper sec. 2) ---
  /// Plate length L, pinned at its centre [m].
  double length_m = 0.72;
  /// Plate chord c [m].
  double chord_m = 0.05;
  /// Plate thickness t [m].
  double thickness_m = 0.003175;
  /// Density of unalloyed titanium [kg/m^3].
  double plate_density_kg_m3 = 4506.0;
  /// Moment of inertia of shaft, clamp and slip ring about the rotation axis [kg m^2].
  double hub_inertia_kg_m2 = 1.0e-4;

  // --- fluid force coefficients ---
  /// Drag coefficient C_Dz of the plate heaving broadside (normal to itself).
  double heave_drag_coefficient = 5.0;
  /// Added-mass coefficient C_a: added mass C_a rho pi c^2 / 4 per unit length.
  double added_mass_coefficient = 1.0;
  /// Thrust coefficient C_T: forward force 1/2 rho C_T c zdot^2 per unit length.
  double thrust_coefficient = 1.2;
  /// Form-drag coefficient C_e of the square leading edge moving forward, on the thickness t.
  double edge_drag_coefficient = 1.0;
  /// Relative amplitude sigma of the turbulent fluctuation of thrust and heave drag.
  double turbulence_intensity = 0.2;
  /// Scales both noise sources, turbulence_intensity and force_noise_n, by this factor (1: the
  /// calibrated plate; 0: noise-free), so that a learner can be tested at other noise levels
  /// (`wpg-learn --mock-noise-scale`). The reward's noise standard deviation scales about
  /// linearly with it. turbulence_intensity * noise_scale must stay <= 1.
  double noise_scale = 1.0;
  /// Correlation time tau of the turbulent fluctuation [s].
  double turbulence_time_s = 0.2;

  // --- bearing ---
  /// Coulomb (dry) friction torque of bearings and slip ring [N m].
  double bearing_coulomb_torque_n_m = 4.0e-3;
  /// Viscous friction coefficient of bearings and slip ring [N m s/rad].
  double bearing_viscous_n_m_s = 1.5e-3;
  /// Angular speed below which Coulomb friction is linearised (ramps from 0) [rad/s].
  double bearing_smoothing_rad_s = 0.02;

  // --- heave servo (paper sec. 2: high-gain linear feedback on a scotch yoke) ---
  /// Natural frequency of the closed position loop [Hz].
  double servo_bandwidth_hz = 10.0;
  /// Damping ratio of the closed position loop.
  double servo_damping = 0.7;
  /// The rig stops with a recoverable tracking_error fault beyond this |z_command - z| [m].
  double max_tracking_error_m = 0.01;

  // --- sensors and timing ---
  /// Sample (and setpoint) rate f_s [Hz].
  double sample_rate_hz = 1000.0;
  /// RK4 steps per sample interval.
  int substeps = 1;
  /// Resolution of the heave encoder [m].
  double z_resolution_m = 5.0e-6;
  /// Resolution of the rotation encoder [rad]: 10000 counts per revolution.
  double x_resolution_rad = 2.0 * std::numbers::pi / 10000.0;
  /// Standard deviation of the load cell's white noise [N].
  double force_noise_n = 0.01;
  /// Static offset of the load cell after taring in still water [N].
  double force_offset_n = 0.05;

  // --- faults ---
  /// Probability that a run ends early in a recoverable timeout fault (to exercise learners).
  double fault_probability = 0.0;
  /// Heave limits reported in info() and enforced by run().
  RigLimits limits{};

  /// These parameters without turbulence and load-cell noise: the deterministic plate on which
  /// optima and convergence are measured.
  MockPlateParams noise_free() const {
    MockPlateParams params = *this;
    params.turbulence_intensity = 0.0;
    params.force_noise_n = 0.0;
    return params;
  }

  /// Throws InvalidArgument naming the first bad field.
  void validate() const {
    constexpr const char* kWho = "MockPlateParams";
    detail::require_positive(kWho, "length_m", length_m);
    detail::require_positive(kWho, "chord_m", chord_m);
    detail::require_positive(kWho, "thickness_m", thickness_m);
    detail::require_positive(kWho, "plate_density_kg_m3", plate_density_kg_m3);
    detail::require_non_negative(kWho, "hub_inertia_kg_m2", hub_inertia_kg_m2);
    detail::require_non_negative(kWho, "heave_drag_coefficient", heave_drag_coefficient);
    detail::require_non_negative(kWho, "added_mass_coefficient", added_mass_coefficient);
    detail::require_non_negative(kWho, "thrust_coefficient", thrust_coefficient);
    detail::require_non_negative(kWho, "edge_drag_coefficient", edge_drag_coefficient);
    detail::require_in_closed(kWho, "turbulence_intensity", turbulence_intensity, 0.0, 1.0);
    detail::require_non_negative(kWho, "noise_scale", noise_scale);
    detail::require_in_closed(kWho, "turbulence_intensity * noise_scale",
                              turbulence_intensity * noise_scale, 0.0, 1.0);
    detail::require_positive(kWho, "turbulence_time_s", turbulence_time_s);
    detail::require_non_negative(kWho, "bearing_coulomb_torque_n_m", bearing_coulomb_torque_n_m);
    detail::require_non_negative(kWho, "bearing_viscous_n_m_s", bearing_viscous_n_m_s);
    detail::require_positive(kWho, "bearing_smoothing_rad_s", bearing_smoothing_rad_s);
    detail::require_positive(kWho, "servo_bandwidth_hz", servo_bandwidth_hz);
    detail::require_positive(kWho, "servo_damping", servo_damping);
    detail::require_positive(kWho, "max_tracking_error_m", max_tracking_error_m);
    detail::require_positive(kWho, "sample_rate_hz", sample_rate_hz);
    if (substeps < 1)
      detail::fail(kWho, "substeps", ">= 1", substeps);
    // RK4 is stable for omega_n h < 2.8; keep a wide margin so that the servo is resolved.
    const double omega_h =
        2.0 * std::numbers::pi * servo_bandwidth_hz / (sample_rate_hz * substeps);
    if (!(omega_h <= 0.5))
      detail::fail(kWho, "2 pi servo_bandwidth_hz / (sample_rate_hz * substeps)",
                   "<= 0.5 for an accurate integration; raise substeps", omega_h);
    detail::require_positive(kWho, "z_resolution_m", z_resolution_m);
    detail::require_positive(kWho, "x_resolution_rad", x_resolution_rad);
    detail::require_non_negative(kWho, "force_noise_n", force_noise_n);
    detail::require_finite(kWho, "force_offset_n", force_offset_n);
    detail::require_in_closed(kWho, "fault_probability", fault_probability, 0.0, 1.0);
    limits.validate();
  }
};

/// The instantaneous state of the simulated plate.
struct MockPlateState {
  double time_s = 0.0;               ///< rig clock t [s]
  double z_m = 0.0;                  ///< heave position z [m]
  double velocity_m_s = 0.0;         ///< heave velocity zdot [m/s]
  double angle_rad = 0.0;            ///< rotation angle x [rad]
  double angular_speed_rad_s = 0.0;  ///< rotation speed xdot = Omega [rad/s]
};

/// What really happened during the recorded periods of the last run, from the model's internal
/// state without sensor noise: the ground truth the sensed StrokeRecord estimates.
struct MockPlateTruth {
  /// E = integral of |F_z zdot| dt over the recorded periods [J] (numerator of paper eq. (1)).
  double energy_j = 0.0;
  /// Rotation Delta x over the recorded periods [rad].
  double distance_rad = 0.0;
  /// Delta x / (k T) [rad/s].
  double mean_angular_speed_rad_s = 0.0;
  /// Largest |z_command - z| at the recorded samples [m].
  double max_tracking_error_m = 0.0;
  /// Cost of transport, paper eq. (1): E / (m g r Delta x).
  double cost_of_transport = 0.0;
  /// Its inverse, the reward: m g r Delta x / E (0 if E = 0).
  double reward = 0.0;
};

}  // namespace wpg
