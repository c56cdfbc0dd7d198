/// @file
/// @brief CostOfTransport: the mechanical cost of transport of paper eq. (1), and its inverse as
/// the reward, from the measured signals of a StrokeRecord.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/reward/lowpass.hpp>
#include <wpg/reward/reward.hpp>
#include <wpg/reward/sampled_calculus.hpp>
#include <wpg/rig/rig_interface.hpp>
#include <wpg/rig/stroke_record.hpp>

namespace wpg {

/// Standard gravity g [m/s^2], the g of paper eq. (1).
inline constexpr double kStandardGravity = 9.80665;

/// Paper eq. (1): the mechanical cost of transport c_mt = E / (m g d) of energy E [J] spent to
/// move a weight m g [N] over a distance d [m]. +inf or -inf for zero travel (by the sign of d).
constexpr double cost_of_transport(double energy_j, double weight_n, double distance_m) noexcept {
  return energy_j / (weight_n * distance_m);
}

/// The inverse of eq. (1), the reward 1 / c_mt = m g d / E: finite and signed for E > 0.
constexpr double transport_reward(double energy_j, double weight_n, double distance_m) noexcept {
  return weight_n * distance_m / energy_j;
}

/// How the static part of the load-cell force is removed before the energy is integrated.
enum class TareMode {
  /// Use F_z as measured.
  none,
  /// Subtract the mean of F_z over the whole periods that are integrated (docs/reward.md,
  /// "Tare"): removes the plate's weight, buoyancy and the load cell's offset.
  mean_over_periods,
};

/// Parameters of CostOfTransport. Defaults describe the paper's plate (sec. 2): unalloyed
/// titanium, 72 x 5 x 0.3175 cm, pinned at its centre.
struct CostOfTransportParams {
  /// Mass m [kg] in the weight m g of eq. (1). Default: the plate, 114.3 cm^3 of titanium at
  /// 4.506 g/cm^3 = 0.515 kg.
  double plate_mass_kg = 0.515;
  /// Gravitational acceleration g [m/s^2]. Default: standard gravity.
  double gravity_m_s2 = kStandardGravity;
  /// Metres travelled per radian of rotation x. Default: 0.36 m, the tip radius (half the
  /// length) of the 72 cm plate. It only scales the reward (paper sec. 3.1).
  double lever_radius_m = 0.36;
  /// Cutoff [Hz] of the zero-phase low-pass applied to z, x and F_z before differentiation.
  /// Must be below half the record's sample rate. 0 disables filtering (then ż is a raw
  /// three-point derivative and amplifies encoder quantisation).
  double lowpass_cutoff_hz = 20.0;
  /// Butterworth order of each pass of the low-pass, in [1, 8].
  int lowpass_order = 4;
  /// Number of leading periods of the record discarded while the rig settles (they still pad
  /// the filter). Rigs that play settling periods without recording them (RunRequest's
  /// settling_periods) need 0 here.
  int settling_periods = 0;
  /// Removal of the static force.
  TareMode tare = TareMode::mean_over_periods;
  /// Energies at or below this [J] count as "no energy": reward 0 and status no_energy. A flap
  /// on MockPlate uses 0.59 J (the optimum) to 3.3 J (the square) at 3 cm and 1 s
  /// (docs/mock-plate.md); 1e-9 J is far below any measurable stroke.
  double energy_floor_j = 1e-9;

  /// The defaults with the plate's mass and lever radius taken from what `info` reports: the
  /// parameters of the rig's own reward.
  static CostOfTransportParams of_rig(const RigInfo& info) noexcept {
    return {.plate_mass_kg = info.plate_mass_kg, .lever_radius_m = info.lever_radius_m};
  }

  /// Throws InvalidArgument naming the first bad field.
  void validate() const {
    constexpr const char* kWho = "CostOfTransport";
    detail::require_positive(kWho, "plate_mass_kg", plate_mass_kg);
    detail::require_positive(kWho, "gravity_m_s2", gravity_m_s2);
    detail::require_positive(kWho, "lever_radius_m", lever_radius_m);
    detail::require_non_negative(kWho, "lowpass_cutoff_hz", lowpass_cutoff_hz);
    if (lowpass_order < 1 || lowpass_order > 8) {
      detail::fail(kWho, "lowpass_order", "in [1, 8]", lowpass_order);
    }
    if (settling_periods < 0)
      detail::fail(kWho, "settling_periods", ">= 0", settling_periods);
    if (tare != TareMode::none && tare != TareMode::mean_over_periods) {
      detail::fail(kWho, "tare", "TareMode::none or TareMode::mean_over_periods",
                   static_cast<int>(tare));
    }
    detail::require_non_negative(kWho, "energy_floor_j", energy_floor_j);
  }
};

/// Why a trial scored as it did.
enum class CostOfTransportStatus {
  /// energy > energy_floor_j: reward = m g d / E.
  ok,
  /// energy <= energy_floor_j (the plate did not heave): reward 0, cost NaN.
  no_energy,
};

/// The result of CostOfTransport::evaluate(): totals over the integrated periods, and the same
/// per period.
struct CostOfTransportBreakdown {
  /// ok, or no_energy when E <= energy_floor_j.
  CostOfTransportStatus status = CostOfTransportStatus::no_energy;
  /// E = ∫ |F_z ż| dt over the whole periods [J], the numerator of eq. (1).
  double energy_j = 0.0;
  /// d = r ∫ ẋ dt over the whole periods [m]; negative for backward travel.
  double distance_m = 0.0;
  /// m g [N].
  double weight_n = 0.0;
  /// The force subtracted from F_z by the tare [N] (0 for TareMode::none).
  double tare_force_n = 0.0;
  /// The integrated periods: start [s], period [s] and count K.
  PeriodWindow window;
  /// E per period [J], window.periods values.
  Eigen::VectorXd period_energy_j;
  /// d per period [m], window.periods values.
  Eigen::VectorXd period_distance_m;

  /// The reward 1 / c_mt = m g d / E: finite and signed when status is ok (0 for zero travel,
  /// negative for backward travel); 0 for no_energy.
  double reward() const noexcept {
    return status == CostOfTransportStatus::ok ? transport_reward(energy_j, weight_n, distance_m)
                                               : 0.0;
  }

  /// The cost of transport c_mt = E / (m g d) of paper eq. (1): +inf or -inf for zero travel
  /// (by the sign of d, which may be -0.0); NaN for no_energy.
  double cost() const noexcept {
    if (status != CostOfTransportStatus::ok)
      return std::numeric_limits<double>::quiet_NaN();
    return wpg::cost_of_transport(energy_j, weight_n, distance_m);
  }
};

/// Computes paper eq. (1) from a measured StrokeRecord, as on the rig: "by filtering and
/// integrating the force measured by the load cell and dividing by the measured angular
/// displacement" (sec. 3.1).
///
/// 1. The record is validated (StrokeRecord::validate()). The first `settling_periods` periods
///    are discarded, and the K >= 1 whole periods that fit after them are integrated.
/// 2. z, x and F_z are low-passed with a zero-phase Butterworth (ZeroPhaseLowPass); ż and ẋ
///    are the derivatives of the filtered positions (differentiate()).
/// 3. The tare is subtracted from F_z, then E = ∫|F_z ż| dt and d = r ∫ẋ dt over each period
///    by the trapezoidal rule (integrate_periods()).
///
/// The filter requires uniform sampling: if `time_s` is given, every interval must be within
/// 1 % of 1 / sample_rate_hz (or set lowpass_cutoff_hz = 0). Derivatives and integrals use the
/// actual times. Filter coefficients are recomputed only when the sample rate changes; the
/// scratch buffers are members, so once warmed up on a record size, evaluate() does not
/// allocate. See docs/reward.md.
class CostOfTransport {
 public:
  using Params = CostOfTransportParams;

  /// Throws InvalidArgument if `params` is invalid.
  explicit CostOfTransport(const Params& params = {}) : m_params(params) { m_params.validate(); }
  /// The reward of the rig described by `info`: Params::of_rig(info). The Learner builds its
  /// default reward this way (RewardOfRig).
  static CostOfTransport of_rig(const RigInfo& info) {
    return CostOfTransport(Params::of_rig(info));
  }

  const Params& params() const noexcept { return m_params; }

  /// Evaluates a record; the result stays valid until the next call (after a throw, breakdown()
  /// is unspecified until the next successful call). Throws InvalidArgument for
  /// a malformed record (StrokeRecord::validate()), a record shorter than settling_periods + 1
  /// periods, or one the filter cannot take (non-uniform times, cutoff >= f_s / 2).
  const CostOfTransportBreakdown& evaluate(const StrokeRecord& record) {
    record.validate();
    if (record.time_s.size() == 0) {
      const double t0 = record.start_time_s;
      const double dt = 1.0 / record.sample_rate_hz;
      compute(record, [t0, dt](Index i) { return t0 + static_cast<double>(i) * dt; });
    } else {
      compute(record, [&record](Index i) { return record.time_s(i); });
    }
    return m_result;
  }

  /// The Reward concept's view of evaluate(): the reward 1 / c_mt with status ok or no_energy,
  /// and the diagnostics energy_j and distance_m; a record evaluate() refuses is invalid_record
  /// with its message.
  void score(const StrokeRecord& record, RewardResult& result) {
    try {
      const CostOfTransportBreakdown& b = evaluate(record);
      result.status =
          b.status == CostOfTransportStatus::ok ? RewardStatus::ok : RewardStatus::no_energy;
      result.value = b.reward();
      result.diagnostics[0] = b.energy_j;
      result.diagnostics[1] = b.distance_m;
    } catch (const InvalidArgument& e) {  // a malformed record: evaluate() checks nothing else
      result.status = RewardStatus::invalid_record;
      result.detail = e.what();
    }
  }

  /// The diagnostics score() reports: "energy_j" (E) and "distance_m" (d).
  static std::span<const std::string_view> diagnostic_names() noexcept {
    static constexpr std::array<std::string_view, 2> kNames{"energy_j", "distance_m"};
    return kNames;
  }

  /// Shorthand for evaluate(record).reward().
  double reward(const StrokeRecord& record) { return evaluate(record).reward(); }

  /// Shorthand for evaluate(record).cost().
  double cost(const StrokeRecord& record) { return evaluate(record).cost(); }

  /// The result of the last evaluate().
  const CostOfTransportBreakdown& breakdown() const noexcept { return m_result; }

 private:
  template <class TimeFn>
  void compute(const StrokeRecord& record, TimeFn time) {
    constexpr const char* kWho = "CostOfTransport";
    const Index n = record.size();
    if (n < 3)
      detail::fail(kWho, "record length", ">= 3 samples", n);
    const double period = record.period_s;

    // Whole periods after the settling ones. The record ends one sample interval after its last
    // sample (each sample stands for the interval that follows it, as in validate()).
    const double t_first = time(Index{0});
    const double t_end = 2.0 * time(n - 1) - time(n - 2);
    const double start = t_first + m_params.settling_periods * period;
    const double fit = (t_end - start) / period;
    const Index periods = fit > 0.0 ? static_cast<Index>(std::floor(fit + 1e-9)) : 0;
    if (periods < 1) {
      detail::fail(kWho, "record duration",
                   "at least (settling_periods + 1) * period_s = " +
                       detail::to_text((m_params.settling_periods + 1) * period) +
                       " s; record more periods or lower settling_periods",
                   t_end - t_first);
    }
    m_result.window = PeriodWindow{.start_s = start, .period_s = period, .periods = periods};

    // Columns z, x, F_z, filtered together in place.
    m_signals.resize(n, 3);
    m_signals.col(0) = record.z_measured_m;
    m_signals.col(1) = record.x_rad;
    m_signals.col(2) = record.force_n;
    if (m_params.lowpass_cutoff_hz > 0.0) {
      prepare_filter(record, time);
      m_filter->apply(m_signals, m_signals);
    }
    auto force = m_signals.col(2);
    m_z_rate.resize(n);
    m_x_rate.resize(n);
    differentiate(time, m_signals.col(0), m_z_rate);
    differentiate(time, m_signals.col(1), m_x_rate);

    m_result.period_energy_j.resize(periods);
    m_result.period_distance_m.resize(periods);
    const PeriodWindow& window = m_result.window;
    m_result.tare_force_n = 0.0;
    if (m_params.tare == TareMode::mean_over_periods) {
      // The per-period buffer is overwritten by the energies below.
      m_result.tare_force_n = integrate_periods(time, force, window, m_result.period_energy_j) /
                              (static_cast<double>(periods) * period);
    }
    // Power |(F_z - F_tare) ż|, in place of the force.
    force = ((force.array() - m_result.tare_force_n) * m_z_rate.array()).abs();
    m_result.energy_j = integrate_periods(time, force, window, m_result.period_energy_j);
    m_result.distance_m = m_params.lever_radius_m *
                          integrate_periods(time, m_x_rate, window, m_result.period_distance_m);
    m_result.period_distance_m *= m_params.lever_radius_m;
    m_result.weight_n = m_params.plate_mass_kg * m_params.gravity_m_s2;
    m_result.status = m_result.energy_j > m_params.energy_floor_j
                          ? CostOfTransportStatus::ok
                          : CostOfTransportStatus::no_energy;
  }

  /// (Re)builds the filter when the sample rate changes, and checks that the record is
  /// uniformly sampled at that rate.
  template <class TimeFn>
  void prepare_filter(const StrokeRecord& record, TimeFn time) {
    constexpr const char* kWho = "CostOfTransport";
    const double rate = record.sample_rate_hz;
    if (!(m_params.lowpass_cutoff_hz < 0.5 * rate)) {
      detail::fail(kWho, "lowpass_cutoff_hz",
                   "< sample_rate_hz / 2 = " + detail::to_text(0.5 * rate) +
                       " Hz of the record; lower it, or set 0 to disable filtering",
                   m_params.lowpass_cutoff_hz);
    }
    if (!m_filter || m_filter->params().sample_rate_hz != rate) {
      m_filter.emplace(ZeroPhaseLowPassParams{.order = m_params.lowpass_order,
                                              .cutoff_hz = m_params.lowpass_cutoff_hz,
                                              .sample_rate_hz = rate,
                                              .pad_samples = -1});
    }
    if (record.time_s.size() != 0) {
      const double interval = 1.0 / rate;
      for (Index i = 1; i < record.size(); ++i) {
        const double dt = time(i) - time(i - 1);
        if (!(std::abs(dt - interval) <= 0.01 * interval)) {
          detail::fail(kWho,
                       "time_s[" + std::to_string(i) + "] - time_s[" + std::to_string(i - 1) + "]",
                       "within 1% of 1 / sample_rate_hz = " + detail::to_text(interval) +
                           " s: the low-pass needs uniform sampling; resample the record, or "
                           "set lowpass_cutoff_hz = 0",
                       dt);
        }
      }
    }
  }

  Params m_params;
  std::optional<ZeroPhaseLowPass> m_filter;
  Eigen::MatrixXd m_signals;
  Eigen::VectorXd m_z_rate, m_x_rate;
  CostOfTransportBreakdown m_result;
};

static_assert(RewardOfRig<CostOfTransport>);

}  // namespace wpg
