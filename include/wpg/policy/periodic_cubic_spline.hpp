/// @file
/// @brief A C2-periodic cubic spline through values at uniform knots over one period.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>

namespace wpg {

/// The periodic cubic spline S(t) through (t_k, y_k), t_k = k T / K for k = 0..K-1, with
/// S(t + T) = S(t) and S, S', S'' continuous everywhere, including across the period boundary
/// (scipy's `CubicSpline(..., bc_type='periodic')` with y_K = y_0).
///
/// K is the number of knots per period (= number of cubic pieces). A fixed K never allocates;
/// `K = Dynamic` allocates only at construction (the fit's temporaries), never to evaluate.
template <int K = Dynamic>
class PeriodicCubicSpline {
 public:
  using Values = Vector<K>;
  /// Per-piece coefficients: on piece k, S(t_k + s) = a_k + b_k s + c_k s^2 + d_k s^3, 0 <= s < h.
  using Coefficients = Eigen::Matrix<double, K, 4>;

  /// Throws InvalidArgument unless the period is finite and > 0, there are >= 3 knots, and every
  /// value is finite.
  PeriodicCubicSpline(double period, const Values& values)
      : m_period(period), m_h(period / static_cast<double>(values.size())) {
    constexpr const char* kWho = "PeriodicCubicSpline";
    detail::require_positive(kWho, "period", period);
    if (values.size() < 3)
      detail::fail(kWho, "number of knots", ">= 3", values.size());
    detail::require_all_finite(kWho, "values", values);
    fit(values);
  }

  double period() const noexcept { return m_period; }
  Index knots() const noexcept { return m_coeffs.rows(); }
  /// Knot spacing h = T / K.
  double knot_spacing() const noexcept { return m_h; }
  const Coefficients& coefficients() const noexcept { return m_coeffs; }

  /// S(t), for any real t (the spline is periodic). NaN for a NaN or infinite t, as are the
  /// derivatives.
  double operator()(double t) const noexcept {
    const auto [k, s] = locate(t);
    return m_coeffs(k, 0) + s * (m_coeffs(k, 1) + s * (m_coeffs(k, 2) + s * m_coeffs(k, 3)));
  }
  /// S'(t).
  double derivative(double t) const noexcept {
    const auto [k, s] = locate(t);
    return m_coeffs(k, 1) + s * (2.0 * m_coeffs(k, 2) + s * 3.0 * m_coeffs(k, 3));
  }
  /// S''(t).
  double second_derivative(double t) const noexcept {
    const auto [k, s] = locate(t);
    return 2.0 * m_coeffs(k, 2) + 6.0 * s * m_coeffs(k, 3);
  }

  /// max_t |S(t)|, exactly: the larger of the knot values and the interior extrema of every
  /// cubic piece (roots of S' within the piece), not a dense sampling.
  double max_abs() const noexcept {
    double peak = 0.0;
    for (Index k = 0; k < knots(); ++k) {
      const double a = m_coeffs(k, 0), b = m_coeffs(k, 1), c = m_coeffs(k, 2), d = m_coeffs(k, 3);
      const auto value = [&](double s) { return a + s * (b + s * (c + s * d)); };
      peak = std::max(peak, std::abs(a));
      // Roots of S'(s) = b + 2c s + 3d s^2 inside the piece.
      double roots[2];
      const int n = quadratic_roots(3.0 * d, 2.0 * c, b, roots);
      for (int i = 0; i < n; ++i) {
        if (roots[i] > 0.0 && roots[i] < m_h)
          peak = std::max(peak, std::abs(value(roots[i])));
      }
    }
    return peak;
  }

  /// max_t |S'(t)|, exactly: S' is quadratic on each piece, so its extrema are at the piece ends
  /// or at the vertex s = -c / (3d).
  double max_abs_derivative() const noexcept {
    double peak = 0.0;
    for (Index k = 0; k < knots(); ++k) {
      const double b = m_coeffs(k, 1), c = m_coeffs(k, 2), d = m_coeffs(k, 3);
      peak = std::max(peak, std::abs(b));
      if (d != 0.0) {
        const double s = -c / (3.0 * d);
        if (s > 0.0 && s < m_h)
          peak = std::max(peak, std::abs(b + s * (2.0 * c + 3.0 * d * s)));
      }
    }
    return peak;
  }

  /// max_t |S''(t)|, exactly: S'' is linear on each piece, so its extrema are at the knots.
  double max_abs_second_derivative() const noexcept {
    return 2.0 * m_coeffs.col(2).cwiseAbs().maxCoeff();
  }

  /// Scales the spline: S <- factor * S.
  PeriodicCubicSpline& operator*=(double factor) noexcept {
    m_coeffs *= factor;
    return *this;
  }

 private:
  struct Location {
    Index piece;
    double s;
  };

  Location locate(double t) const noexcept {
    double tau = std::fmod(t, m_period);
    if (std::isnan(tau))  // t was NaN or infinite: NaN out, without indexing by a NaN
      return {0, tau};
    if (tau < 0.0)
      tau += m_period;
    const Index k = std::min<Index>(static_cast<Index>(tau / m_h), knots() - 1);
    return {k, tau - static_cast<double>(k) * m_h};
  }

  /// Real roots of p x^2 + q x + r = 0 (degenerating to the linear case); returns their count.
  /// The coefficients are first divided by the power of two nearest their largest magnitude, so
  /// that q^2 - 4pr neither overflows nor underflows at any scale, and the roots keep exactly the
  /// bits they would have without the scaling.
  static int quadratic_roots(double p, double q, double r, double* roots) noexcept {
    const double scale = std::max({std::abs(p), std::abs(q), std::abs(r)});
    if (scale == 0.0)
      return 0;
    const int exponent = std::ilogb(scale);
    p = std::scalbn(p, -exponent);
    q = std::scalbn(q, -exponent);
    r = std::scalbn(r, -exponent);
    if (std::abs(p) <= 1e-14 * std::scalbn(scale, -exponent)) {
      if (q == 0.0)
        return 0;
      roots[0] = -r / q;
      return 1;
    }
    const double disc = q * q - 4.0 * p * r;
    if (disc < 0.0)
      return 0;
    // Numerically stable form: avoids cancellation between q and sqrt(disc).
    const double w = -0.5 * (q + std::copysign(std::sqrt(disc), q));
    roots[0] = w / p;
    roots[1] = w != 0.0 ? r / w : roots[0];
    return 2;
  }

  /// Solves the cyclic tridiagonal system M_{k-1} + 4 M_k + M_{k+1} = 6 (y_{k+1} - 2 y_k +
  /// y_{k-1}) / h^2 for the knot curvatures M (Sherman-Morrison on the Thomas algorithm), then
  /// forms each piece's polynomial coefficients.
  void fit(const Values& y) {
    const Index n = y.size();
    const auto wrap = [n](Index k) { return (k + n) % n; };
    Values rhs(n);
    for (Index k = 0; k < n; ++k) {
      rhs(k) = 6.0 * (y(wrap(k + 1)) - 2.0 * y(k) + y(wrap(k - 1))) / (m_h * m_h);
    }
    // Cyclic system A M = rhs with A = tridiag(1, 4, 1) plus corners A(0,n-1) = A(n-1,0) = 1.
    // Write A = T + u v^T with u = (gamma, 0, ..., 0, 1), v = (1, 0, ..., 0, 1/gamma).
    const double gamma = -4.0;
    Values diag = Values::Constant(n, 4.0);
    diag(0) -= gamma;
    diag(n - 1) -= 1.0 / gamma;
    Values u = Values::Zero(n);
    u(0) = gamma;
    u(n - 1) = 1.0;
    Values x = rhs;
    Values z = u;
    thomas(diag, x, z);
    const double factor = (x(0) + x(n - 1) / gamma) / (1.0 + z(0) + z(n - 1) / gamma);
    const Values m = x - factor * z;

    m_coeffs.resize(n, 4);
    for (Index k = 0; k < n; ++k) {
      const double m0 = m(k), m1 = m(wrap(k + 1));
      m_coeffs(k, 0) = y(k);
      m_coeffs(k, 1) = (y(wrap(k + 1)) - y(k)) / m_h - m_h * (2.0 * m0 + m1) / 6.0;
      m_coeffs(k, 2) = 0.5 * m0;
      m_coeffs(k, 3) = (m1 - m0) / (6.0 * m_h);
    }
  }

  /// In-place Thomas algorithm for tridiag(1, diag, 1), solving for two right-hand sides at once.
  static void thomas(Values diag, Values& x1, Values& x2) {
    const Index n = diag.size();
    for (Index k = 1; k < n; ++k) {
      const double w = 1.0 / diag(k - 1);
      diag(k) -= w;
      x1(k) -= w * x1(k - 1);
      x2(k) -= w * x2(k - 1);
    }
    x1(n - 1) /= diag(n - 1);
    x2(n - 1) /= diag(n - 1);
    for (Index k = n - 2; k >= 0; --k) {
      x1(k) = (x1(k) - x1(k + 1)) / diag(k);
      x2(k) = (x2(k) - x2(k + 1)) / diag(k);
    }
  }

  double m_period;
  double m_h;
  Coefficients m_coeffs;
};

}  // namespace wpg
