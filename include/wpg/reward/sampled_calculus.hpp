/// @file
/// @brief Derivatives and whole-period trapezoidal integrals of sampled signals.
///
/// Both work on any strictly increasing sample times, given as a callable `time(i)` returning
/// t_i [s] (for example `[&](Index i) { return record.time(i); }`), so uniform and non-uniform
/// sampling take the same path. See docs/reward.md, "Derivatives and integrals".
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>

namespace wpg {

/// dy/dt at every sample: the derivative at t_i of the quadratic through three neighbouring
/// samples (i-1, i, i+1 inside; the first or last three at the ends). Second-order accurate on
/// non-uniform grids. It does not smooth: differentiate a low-passed signal (ZeroPhaseLowPass)
/// so that encoder quantisation is not amplified by 1 / dt.
///
/// Throws InvalidArgument if y has fewer than 3 samples or dydt has a different length.
template <class TimeFn>
void differentiate(TimeFn&& time, const Eigen::Ref<const Eigen::VectorXd>& y,
                   Eigen::Ref<Eigen::VectorXd> dydt) {
  const Index n = y.size();
  if (n < 3)
    detail::fail("differentiate", "signal length", ">= 3 samples", n);
  if (dydt.size() != n) {
    detail::fail("differentiate", "output length", "equal to the input length " + std::to_string(n),
                 dydt.size());
  }
  // Derivative at t_j of the quadratic through (t_0, y0), (t_1, y1), (t_2, y2), with
  // h1 = t_1 - t_0, h2 = t_2 - t_1: the Lagrange weights differentiated, over the common
  // denominator h1 h2 (h1 + h2) so that each sample costs one division.
  const auto at_first = [](double h1, double h2, double y0, double y1, double y2) {
    const double h = h1 + h2;
    return (-(2.0 * h1 + h2) * h2 * y0 + h * h * y1 - h1 * h1 * y2) / (h1 * h2 * h);
  };
  const auto at_middle = [](double h1, double h2, double y0, double y1, double y2) {
    const double h = h1 + h2;
    return (-h2 * h2 * y0 + (h2 - h1) * h * y1 + h1 * h1 * y2) / (h1 * h2 * h);
  };
  const auto at_last = [](double h1, double h2, double y0, double y1, double y2) {
    const double h = h1 + h2;
    return (h2 * h2 * y0 - h * h * y1 + (h1 + 2.0 * h2) * h1 * y2) / (h1 * h2 * h);
  };
  double t_prev = time(Index{0});
  double t_here = time(Index{1});
  double h_prev = t_here - t_prev;
  dydt(0) = at_first(h_prev, time(Index{2}) - t_here, y(0), y(1), y(2));
  for (Index i = 1; i + 1 < n; ++i) {
    const double t_next = time(i + 1);
    const double h_next = t_next - t_here;
    dydt(i) = at_middle(h_prev, h_next, y(i - 1), y(i), y(i + 1));
    t_here = t_next;
    h_prev = h_next;
  }
  dydt(n - 1) = at_last(time(n - 2) - time(n - 3), h_prev, y(n - 3), y(n - 2), y(n - 1));
}

/// K consecutive whole periods [start_s + k T, start_s + (k + 1) T], k = 0 .. periods - 1.
struct PeriodWindow {
  /// Start of the first period [s].
  double start_s = 0.0;
  /// Period T [s].
  double period_s = 1.0;
  /// Number K of whole periods.
  Index periods = 1;

  /// End of the last period [s].
  double end_s() const noexcept { return start_s + static_cast<double>(periods) * period_s; }
};

/// Integrates y over each period of `window` by the trapezoidal rule on the piecewise-linear
/// interpolant of the samples (a period boundary between two samples is interpolated), writes
/// the K integrals into `per_period` and returns their sum.
///
/// The window must start at or after t_0 and may end up to one sample interval
/// (t_{n-1} - t_{n-2}) after the last sample t_{n-1}, as a record of K T f_s samples does. The
/// closing segment [t_{n-1}, end] then takes its end value one period earlier, y(end - T): the
/// periodic trapezoidal rule, exact for steady periodic signals sampled at f_s = P / T
/// (trigonometric polynomials of degree < P are integrated exactly).
///
/// Throws InvalidArgument if the window does not fit, y has fewer than 3 samples, or
/// per_period's length differs from window.periods.
template <class TimeFn>
double integrate_periods(TimeFn&& time, const Eigen::Ref<const Eigen::VectorXd>& y,
                         const PeriodWindow& window, Eigen::Ref<Eigen::VectorXd> per_period) {
  constexpr const char* kWho = "integrate_periods";
  const Index n = y.size();
  if (n < 3)
    detail::fail(kWho, "signal length", ">= 3 samples", n);
  if (window.periods < 1)
    detail::fail(kWho, "window.periods", ">= 1", window.periods);
  detail::require_positive(kWho, "window.period_s", window.period_s);
  if (per_period.size() != window.periods) {
    detail::fail(kWho, "per_period length",
                 "equal to window.periods = " + std::to_string(window.periods), per_period.size());
  }
  const double t_first = time(Index{0});
  const double t_last = time(n - 1);
  const double last_interval = t_last - time(n - 2);
  // Relative slack for the rounding of start + K T against sample times.
  const double slack = 1e-9 * (std::abs(t_last) + window.period_s);
  if (!(window.start_s >= t_first - slack)) {
    detail::fail(kWho, "window.start_s", ">= the first sample time " + detail::to_text(t_first),
                 window.start_s);
  }
  const double end = window.end_s();
  if (!(end <= t_last + last_interval + slack)) {
    detail::fail(kWho, "window end",
                 "<= the last sample time plus one sample interval = " +
                     detail::to_text(t_last + last_interval),
                 end);
  }

  // Index of the interval [t_i, t_{i+1}] holding tau (clamped to [0, n - 2]), by bisection.
  const auto interval_of = [&](double tau) {
    Index lo = 0;
    Index hi = n - 1;
    while (hi - lo > 1) {
      const Index mid = lo + (hi - lo) / 2;
      if (time(mid) <= tau) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return lo;
  };
  const auto value_at = [&](Index i, double tau) {
    const double t0 = time(i);
    const double w = (tau - t0) / (time(i + 1) - t0);
    return y(i) + w * (y(i + 1) - y(i));
  };
  // Integral of the interpolant from t_0 to tau <= t_{n-1}; `i` is tau's interval, and the sum
  // over whole intervals before it is carried in `cumulative` from the previous call.
  Index done = 0;           // intervals [t_j, t_{j+1}], j < done, are summed in `cumulative`
  double cumulative = 0.0;  // integral from t_0 to t_done
  const auto integral_to = [&](double tau) {
    const double tau_in = std::min(std::max(tau, t_first), t_last);
    const Index i = interval_of(tau_in);
    for (; done < i; ++done) {
      cumulative += 0.5 * (time(done + 1) - time(done)) * (y(done) + y(done + 1));
    }
    const double t_i = time(i);
    double result = cumulative + 0.5 * (tau_in - t_i) * (y(i) + value_at(i, tau_in));
    if (tau > t_last) {
      // Periodic closing segment to tau, ending at the value one period earlier.
      const double wrapped = tau - window.period_s;
      result += 0.5 * (tau - t_last) * (y(n - 1) + value_at(interval_of(wrapped), wrapped));
    }
    return result;
  };

  double total = 0.0;
  double previous = integral_to(window.start_s);
  for (Index k = 0; k < window.periods; ++k) {
    const double next = integral_to(window.start_s + static_cast<double>(k + 1) * window.period_s);
    per_period(k) = next - previous;
    total += per_period(k);
    previous = next;
  }
  return total;
}

}  // namespace wpg
