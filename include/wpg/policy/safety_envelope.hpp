/// @file
/// @brief SafetyEnvelope: rejects a stroke before it reaches the rig.
#pragma once

#include <optional>
#include <string>

#include <wpg/core/error.hpp>
#include <wpg/policy/policy.hpp>

namespace wpg {

/// Limits on a stroke's exact peaks, checked on the waveform before it is sampled and sent.
struct SafetyEnvelopeParams {
  /// Largest allowed peak |z| [m].
  double max_abs_z_m = 0.05;
  /// Largest allowed peak |z'| [m/s].
  double max_abs_velocity_m_s = 0.8;
  /// Largest allowed peak |z''| [m/s^2].
  double max_abs_acceleration_m_s2 = 30.0;

  void validate() const {
    detail::require_positive("SafetyEnvelopeParams", "max_abs_z_m", max_abs_z_m);
    detail::require_positive("SafetyEnvelopeParams", "max_abs_velocity_m_s", max_abs_velocity_m_s);
    detail::require_positive("SafetyEnvelopeParams", "max_abs_acceleration_m_s2",
                             max_abs_acceleration_m_s2);
  }
};

/// Which limit a stroke broke, by how much. A value, not an exception: a rejected stroke is an
/// expected outcome of learning, to be logged and skipped.
struct SafetyViolation {
  const char* quantity;  ///< "|z|", "|z'|" or "|z''|"
  double value;          ///< the stroke's exact peak
  double limit;          ///< the envelope's limit

  std::string message() const {
    return std::string("peak ") + quantity + " " + detail::to_text(value) + " exceeds the limit " +
           detail::to_text(limit);
  }
};

/// Checks the exact peaks of a PeriodicWaveform (not a sampling of it) against limits.
class SafetyEnvelope {
 public:
  explicit SafetyEnvelope(SafetyEnvelopeParams params = {}) : m_params(params) {
    m_params.validate();
  }

  const SafetyEnvelopeParams& params() const noexcept { return m_params; }

  /// The first violated limit, or nothing if the stroke is inside the envelope (up to rounding:
  /// detail::within_limit()).
  template <PeriodicWaveform W>
  std::optional<SafetyViolation> check(const W& z) const noexcept {
    if (const double v = z.amplitude(); !detail::within_limit(v, m_params.max_abs_z_m)) {
      return SafetyViolation{"|z|", v, m_params.max_abs_z_m};
    }
    if (const double v = z.peak_velocity();
        !detail::within_limit(v, m_params.max_abs_velocity_m_s)) {
      return SafetyViolation{"|z'|", v, m_params.max_abs_velocity_m_s};
    }
    if (const double v = z.peak_acceleration();
        !detail::within_limit(v, m_params.max_abs_acceleration_m_s2)) {
      return SafetyViolation{"|z''|", v, m_params.max_abs_acceleration_m_s2};
    }
    return std::nullopt;
  }

 private:
  SafetyEnvelopeParams m_params;
};

}  // namespace wpg
