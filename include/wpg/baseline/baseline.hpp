/// @file
/// @brief The baselines b of the WP update dw = -eta (J(w+z) - b) z (paper eqs. (2), (13)).
#pragma once

#include <concepts>
#include <istream>
#include <optional>
#include <ostream>

#include <wpg/core/error.hpp>
#include <wpg/detail/text_io.hpp>

namespace wpg {

/// What WeightPerturbation needs of a baseline.
///
/// - `value()` is the b to use in the next update, or std::nullopt while the baseline has no
///   value yet; WeightPerturbation then uses b = J(w+z), so that update is zero;
/// - `observe(j)` is called with J(w+z) after each update;
/// - `B::evaluates_center` is true for a baseline that needs J(w) measured before every update.
///   WeightPerturbation then asks for w first, passes the result to `observe_center(j)`, and only
///   then asks for w + z;
/// - `save(os)` / `load(is)` round-trip the state exactly.
template <class B>
concept Baseline = requires(B b, const B cb, double j, std::ostream& os, std::istream& is) {
  { cb.value() } -> std::same_as<std::optional<double>>;
  b.observe(j);
  { B::evaluates_center } -> std::convertible_to<bool>;
  cb.save(os);
  b.load(is);
}
&&(!B::evaluates_center || requires(B b, double j) { b.observe_center(j); });

/// b = 0: the plain WP update dw = -eta J(w+z) z. Unbiased, but J(w) enters the noise term xi of
/// paper eq. (13) in full.
class NoBaseline {
 public:
  static constexpr bool evaluates_center = false;
  std::optional<double> value() const noexcept { return 0.0; }
  void observe(double) noexcept {}
  void save(std::ostream&) const {}
  void load(std::istream&) {}
};

/// A fixed b chosen by the user, for example a known typical reward.
class ConstantBaseline {
 public:
  /// Throws InvalidArgument unless b is finite.
  explicit ConstantBaseline(double b = 0.0) : m_b(b) {
    detail::require_finite("ConstantBaseline", "b", b);
  }
  static constexpr bool evaluates_center = false;
  std::optional<double> value() const noexcept { return m_b; }
  void observe(double) noexcept {}
  void save(std::ostream& os) const { detail::write_scalar(os, "constant_baseline.b", m_b); }
  void load(std::istream& is) {
    const double b = detail::read_scalar(is, "constant_baseline.b");
    if (!std::isfinite(b))
      throw FormatError("state: constant_baseline.b is not finite");
    m_b = b;
  }

 private:
  double m_b;
};

/// Exponential moving average of the observed values: b <- gamma J + (1 - gamma) b, where the
/// first observed J initialises b. The first update therefore has b = J and moves nothing.
class MovingAverageBaseline {
 public:
  /// Throws InvalidArgument unless 0 < gamma <= 1.
  explicit MovingAverageBaseline(double gamma = 0.2) : m_gamma(gamma) {
    detail::require_in_half_open("MovingAverageBaseline", "gamma", gamma, 0.0, 1.0);
  }
  static constexpr bool evaluates_center = false;
  double gamma() const noexcept { return m_gamma; }
  std::optional<double> value() const noexcept { return m_b; }
  void observe(double j) noexcept { m_b = m_b ? m_gamma * j + (1.0 - m_gamma) * *m_b : j; }

  void save(std::ostream& os) const {
    detail::write_optional(os, "moving_average_baseline.b", m_b);
  }
  void load(std::istream& is) { m_b = detail::read_optional(is, "moving_average_baseline.b"); }

 private:
  double m_gamma;
  std::optional<double> m_b;
};

/// b = J(w), measured on the rig before every perturbed trial: the baseline of paper eq. (2)
/// and the SNR-optimal one of sec. 5.3. It costs two evaluations per update: `ask()` returns w,
/// then w + z.
class EvaluatedBaseline {
 public:
  static constexpr bool evaluates_center = true;
  std::optional<double> value() const noexcept { return m_b; }
  void observe_center(double j) noexcept { m_b = j; }
  void observe(double) noexcept {}

  void save(std::ostream& os) const { detail::write_optional(os, "evaluated_baseline.b", m_b); }
  void load(std::istream& is) { m_b = detail::read_optional(is, "evaluated_baseline.b"); }

 private:
  std::optional<double> m_b;
};

static_assert(Baseline<NoBaseline>);
static_assert(Baseline<ConstantBaseline>);
static_assert(Baseline<MovingAverageBaseline>);
static_assert(Baseline<EvaluatedBaseline>);

}  // namespace wpg
