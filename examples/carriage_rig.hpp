// CarriageRig: a heaving foil on a towing carriage, simulated. It is a rig as a lab writes its own
// against wpg's public API (wpg::RigInterface), with a model standing in for the hardware.
//
// Per sample interval h = 1 / f_s:
//   heave      an ideal actuator: z is the setpoint; z' and z'' are the central differences of
//              the periodic setpoints;
//   carriage   M u' = k_t z'^2 - k_d u|u|, x' = u (semi-implicit Euler): the foil's thrust
//              against the carriage's quadratic drag;
//   load cell  F = m_a z'' + c_d z'|z'| + sigma xi: added mass, heave drag and Gaussian noise.
// The carriage travel x is reported in StrokeRecord::x_rad. It is in metres here, so
// RigInfo::lever_radius_m = 1. The carriage's speed and position, the clock, the held z and the
// noise generator carry over from run to run; save() and load() write and read all of them, so
// a checkpointed run resumes bit for bit (wpg::CheckpointableRig).
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <ostream>
#include <random>
#include <span>
#include <string>
#include <string_view>

#include <wpg/wpg.hpp>

struct CarriageRigParams {
  std::uint64_t seed = 1;               ///< seed of the load-cell noise
  double sample_rate_hz = 500.0;        ///< f_s, of setpoints and samples [Hz]
  double foil_mass_kg = 1.0;            ///< m, the mass of the cost of transport [kg]
  double carriage_mass_kg = 5.0;        ///< M, carriage and foil [kg]
  double added_mass_kg = 0.5;           ///< m_a [kg]
  double heave_drag_n_s2_m2 = 20.0;     ///< c_d [N s^2/m^2]
  double thrust_n_s2_m2 = 10.0;         ///< k_t [N s^2/m^2]
  double carriage_drag_n_s2_m2 = 40.0;  ///< k_d [N s^2/m^2]
  double force_noise_n = 0.02;          ///< sigma, standard deviation of the load cell [N]
  wpg::RigLimits limits{};              ///< the heave limits run() enforces

  /// Throws wpg::InvalidArgument naming the first bad field.
  void validate() const {
    static constexpr const char* kNames[] = {
        "sample_rate_hz",     "foil_mass_kg",   "carriage_mass_kg",      "added_mass_kg",
        "heave_drag_n_s2_m2", "thrust_n_s2_m2", "carriage_drag_n_s2_m2", "force_noise_n"};
    const double values[] = {sample_rate_hz,        foil_mass_kg,       carriage_mass_kg,
                             added_mass_kg,         heave_drag_n_s2_m2, thrust_n_s2_m2,
                             carriage_drag_n_s2_m2, force_noise_n};
    for (int i = 0; i < 8; ++i) {  // the first three must be > 0, the others >= 0
      if (!std::isfinite(values[i]) || !(i < 3 ? values[i] > 0.0 : values[i] >= 0.0))
        throw wpg::InvalidArgument(std::string("CarriageRigParams: ") + kNames[i] + " must be " +
                                   (i < 3 ? "> 0" : ">= 0") + " (got " + std::to_string(values[i]) +
                                   ")");
    }
    limits.validate();
  }
};

class CarriageRig {
 public:
  explicit CarriageRig(CarriageRigParams params = {}) : m_params(params), m_rng(params.seed) {
    m_params.validate();
    m_info = {.sample_rate_hz = params.sample_rate_hz,
              .plate_mass_kg = params.foil_mass_kg,
              .lever_radius_m = 1.0,  // x is in metres
              .limits = params.limits};
  }

  const wpg::RigInfo& info() const noexcept { return m_info; }

  wpg::RigStatus run(std::span<const double> setpoints, const wpg::RunRequest& request,
                     wpg::StrokeRecord& record) {
    wpg::check_trajectory(m_info, setpoints, request, m_held_z_m);  // throws before moving
    record.prepare(m_info.sample_rate_hz, request.period_s, request.periods);
    const CarriageRigParams& p = m_params;
    const std::size_t n = setpoints.size();
    const std::size_t settling = n * static_cast<std::size_t>(request.settling_periods);
    const double fs = m_info.sample_rate_hz;
    for (std::size_t i = 0; i < settling + static_cast<std::size_t>(record.size()); ++i) {
      const double prev = setpoints[(i + n - 1) % n], z = setpoints[i % n];
      const double next = setpoints[(i + 1) % n];
      const double v = 0.5 * (next - prev) * fs, a = (next - 2.0 * z + prev) * fs * fs;
      if (i >= settling) {
        const auto j = static_cast<wpg::Index>(i - settling);
        if (j == 0)
          record.start_time_s = static_cast<double>(m_samples) / fs;
        record.z_command_m(j) = record.z_measured_m(j) = z;
        record.x_rad(j) = m_position_m;
        // A fresh distribution per draw: a kept one caches a value that save() would miss.
        const double xi = std::normal_distribution<double>()(m_rng);
        record.force_n(j) =
            p.added_mass_kg * a + p.heave_drag_n_s2_m2 * v * std::abs(v) + p.force_noise_n * xi;
      }
      const double push = p.thrust_n_s2_m2 * v * v;
      const double drag = p.carriage_drag_n_s2_m2 * m_speed_m_s * std::abs(m_speed_m_s);
      m_speed_m_s += (push - drag) / (p.carriage_mass_kg * fs);
      m_position_m += m_speed_m_s / fs;
      ++m_samples;
    }
    m_held_z_m = setpoints[0];
    return {};
  }

  /// Parks the foil at z = 0 (the actuator is ideal); the carriage is not simulated meanwhile.
  wpg::RigStatus stop() {
    m_held_z_m = 0.0;
    return {};
  }

  /// The evolving state as one line of exact text: shortest round-trip doubles, the sample
  /// count and the generator. load() reads it back into a rig built with the same parameters.
  void save(std::ostream& os) const {
    os << "carriage_rig";
    for (const double value : {m_speed_m_s, m_position_m, m_held_z_m}) {
      char text[32];
      os << ' ' << std::string_view(text, std::to_chars(text, text + sizeof text, value).ptr);
    }
    os << ' ' << m_samples << ' ' << m_rng << '\n';
  }
  void load(std::istream& is) {
    std::string key;
    double speed = 0.0, position = 0.0, held = 0.0;
    std::uint64_t samples = 0;
    wpg::Rng rng;
    if (!(is >> key >> speed >> position >> held >> samples >> rng) || key != "carriage_rig" ||
        !std::isfinite(speed + position + held))
      throw wpg::FormatError("CarriageRig::load: the text is not a carriage_rig state");
    m_speed_m_s = speed, m_position_m = position, m_held_z_m = held;
    m_samples = samples, m_rng = rng;
  }

 private:
  CarriageRigParams m_params;
  wpg::RigInfo m_info;
  wpg::Rng m_rng;
  double m_speed_m_s = 0.0, m_position_m = 0.0, m_held_z_m = 0.0;
  std::uint64_t m_samples = 0;  // the clock, in samples
};

static_assert(wpg::RigInterface<CarriageRig>);
static_assert(wpg::CheckpointableRig<CarriageRig>);
