/// @file
/// @brief Closed-form SNR of the WP update (paper sec. 5, eqs. (5)-(14)) for Gaussian and shell
/// sampling, first order and exact for an isotropic quadratic cost, and the SNR-optimal sampling
/// magnitudes. Derivations: docs/snr.md.
///
/// Every formula is for the update dw = -eta (J(w0 + z) + v - b) z with eta = 1 (eta cancels in
/// every ratio). The cost near w0 is J(w0 + z) = J0 + g.z + (h/2)|z|^2, v is mean-zero additive
/// measurement noise of variance sigma_v^2, independent of z, and e = J0 - b is the baseline error.
/// With h = 0 this is the first-order (Taylor) model of paper secs. 5.2-5.3.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>

namespace wpg::snr {

/// The local cost model the closed forms describe (see the file comment).
struct QuadraticModel {
  /// N, the number of parameters. The SNR needs a direction perpendicular to the gradient: N >= 2.
  Index dim = 2;
  /// |g| = |dJ/dw| at w0. Must be > 0: eq. (5) projects on g / |g|.
  double gradient_norm = 1.0;
  /// h, the Hessian of J is h I. 0 gives the first-order model of the paper.
  double curvature = 0.0;
  /// sigma_v^2, the variance of the additive noise v.
  double noise_variance = 0.0;
  /// e = J(w0) - b, the error of the baseline b. 0 is the SNR-optimal baseline b = J(w0).
  double baseline_error = 0.0;

  /// Throws InvalidArgument naming the first bad field.
  void validate() const {
    constexpr const char* kWho = "snr::QuadraticModel";
    if (dim < 2)
      detail::fail(kWho, "dim", ">= 2 (the SNR needs a direction perpendicular to the gradient)",
                   dim);
    if (!(gradient_norm > 0.0) || !std::isfinite(gradient_norm)) {
      detail::fail(kWho, "gradient_norm",
                   "finite and > 0 (the SNR of eq. (5) is undefined at a zero gradient)",
                   gradient_norm);
    }
    detail::require_finite(kWho, "curvature", curvature);
    detail::require_non_negative(kWho, "noise_variance", noise_variance);
    detail::require_finite(kWho, "baseline_error", baseline_error);
  }
};

/// Second moments of one update, per eta^2: the inputs of both SNR definitions.
struct UpdatePower {
  /// E[|dw_par|^2], the power along the true gradient (numerator of paper eq. (5)).
  double parallel = 0.0;
  /// E[|dw_perp|^2], the power perpendicular to it (denominator of paper eq. (5)).
  double perpendicular = 0.0;
  /// |E[dw]|^2, the squared norm of the expected update.
  double mean_norm_sq = 0.0;
};

/// The SNR of paper eq. (5): E[|dw_par|^2] / E[|dw_perp|^2].
inline double snr(const UpdatePower& p) {
  return p.parallel / p.perpendicular;
}

/// The alternative definition used in parts of the literature (e.g. Roberts & Tedrake 2009):
/// |E[dw]|^2 / E[|dw - E[dw]|^2], the expected update against its spread about that mean. It is
/// NOT eq. (5): for noiseless first-order Gaussian sampling it is 1/(N+1), not 3/(N-1).
inline double snr_about_mean(const UpdatePower& p) {
  return p.mean_norm_sq / (p.parallel + p.perpendicular - p.mean_norm_sq);
}

/// Paper eq. (14): SNR = (phi + 3) / ((N - 1)(phi + 1)). The same form holds for the shell and
/// for the quadratic cost with the phi of gaussian_phi() / shell_phi(). phi = +infinity gives the
/// random-walk value 1/(N-1).
inline double snr_from_phi(Index dim, double phi) {
  if (dim < 2)
    detail::fail("snr::snr_from_phi", "dim", ">= 2", dim);
  if (!(phi >= 0.0))
    detail::fail("snr::snr_from_phi", "phi", ">= 0", phi);
  const double n1 = static_cast<double>(dim - 1);
  if (std::isinf(phi))
    return 1.0 / n1;
  return (phi + 3.0) / (n1 * (phi + 1.0));
}

/// Paper eq. (12): 3 / (N - 1), the SNR of noiseless first-order sampling (phi = 0).
inline double noiseless_first_order_snr(Index dim) {
  return snr_from_phi(dim, 0.0);
}

/// The phi of paper eq. (14) from its parts, as printed:
/// phi = ((J - b)^2 + sigma_v^2) / (sigma^2 |J_w|^2), for Gaussian sampling with std sigma.
inline double paper_eq14_phi(double baseline_error, double noise_std, double sigma,
                             double gradient_norm) {
  constexpr const char* kWho = "snr::paper_eq14_phi";
  detail::require_finite(kWho, "baseline_error", baseline_error);
  detail::require_non_negative(kWho, "noise_std", noise_std);
  detail::require_positive(kWho, "sigma", sigma);
  detail::require_positive(kWho, "gradient_norm", gradient_norm);
  return (baseline_error * baseline_error + noise_std * noise_std) /
         (sigma * sigma * gradient_norm * gradient_norm);
}

/// phi for Gaussian sampling z ~ N(0, sigma^2 I) on the quadratic model, exact (docs/snr.md):
/// phi = (e^2 + sigma_v^2 + h e (N+2) sigma^2 + (h^2/4)(N+2)(N+4) sigma^4) / (sigma^2 |g|^2).
/// With h = 0 it is paper_eq14_phi().
inline double gaussian_phi(const QuadraticModel& m, double sigma) {
  m.validate();
  detail::require_positive("snr::gaussian_phi", "sigma", sigma);
  const double n = static_cast<double>(m.dim);
  const double s2 = sigma * sigma;
  const double e = m.baseline_error;
  const double h = m.curvature;
  const double error_power = e * e + m.noise_variance + h * e * (n + 2.0) * s2 +
                             0.25 * h * h * (n + 2.0) * (n + 4.0) * s2 * s2;
  return error_power / (s2 * m.gradient_norm * m.gradient_norm);
}

/// phi for shell sampling z = r u, u uniform on the unit sphere, on the quadratic model, exact
/// (docs/snr.md): phi = (N + 2) ((e + h r^2 / 2)^2 + sigma_v^2) / (r^2 |g|^2). With h = 0 this is
/// the first-order shell result (N + 2)(e^2 + sigma_v^2) / (r^2 |g|^2).
inline double shell_phi(const QuadraticModel& m, double radius) {
  m.validate();
  detail::require_positive("snr::shell_phi", "radius", radius);
  const double n = static_cast<double>(m.dim);
  const double r2 = radius * radius;
  const double offset = m.baseline_error + 0.5 * m.curvature * r2;  // h r^2/2 acts as a baseline
  return (n + 2.0) * (offset * offset + m.noise_variance) /
         (r2 * m.gradient_norm * m.gradient_norm);
}

/// Exact update power of Gaussian sampling (per eta^2):
/// parallel = sigma^4 |g|^2 (3 + phi), perpendicular = sigma^4 |g|^2 (N-1)(1 + phi),
/// mean_norm_sq = sigma^4 |g|^2.
inline UpdatePower gaussian_update_power(const QuadraticModel& m, double sigma) {
  const double phi = gaussian_phi(m, sigma);
  const double k = std::pow(sigma, 4) * m.gradient_norm * m.gradient_norm;
  return {.parallel = k * (3.0 + phi),
          .perpendicular = k * static_cast<double>(m.dim - 1) * (1.0 + phi),
          .mean_norm_sq = k};
}

/// Exact update power of shell sampling (per eta^2), with k = r^4 |g|^2 / (N (N+2)):
/// parallel = k (3 + phi), perpendicular = k (N-1)(1 + phi), mean_norm_sq = r^4 |g|^2 / N^2.
inline UpdatePower shell_update_power(const QuadraticModel& m, double radius) {
  const double phi = shell_phi(m, radius);
  const double n = static_cast<double>(m.dim);
  const double r4g2 = std::pow(radius, 4) * m.gradient_norm * m.gradient_norm;
  const double k = r4g2 / (n * (n + 2.0));
  return {.parallel = k * (3.0 + phi),
          .perpendicular = k * (n - 1.0) * (1.0 + phi),
          .mean_norm_sq = r4g2 / (n * n)};
}

/// The SNR-optimal sampling parameter of one distribution and the SNR it reaches.
struct Optimum {
  /// sigma for the Gaussian, r for the shell. 0 means the SNR is largest in the limit of small
  /// magnitude (no noise, no baseline error); +infinity means it grows without bound in
  /// magnitude towards its supremum (no curvature).
  double parameter = 0.0;
  /// The RMS norm sqrt(E|z|^2) at `parameter`: sigma sqrt(N), or r.
  double magnitude = 0.0;
  /// The SNR of eq. (5) there (its limit when `parameter` is 0 or +infinity).
  double snr = 0.0;
};

}  // namespace wpg::snr

namespace wpg::detail {

/// s = sqrt(e^2 + sigma_v^2): the baseline error and the noise enter both optima only through it.
inline double error_scale(const snr::QuadraticModel& m) {
  return std::sqrt(m.baseline_error * m.baseline_error + m.noise_variance);
}

/// Both optima without curvature: the SNR grows with the magnitude towards its phi = 0 value.
inline snr::Optimum optimum_without_curvature(const snr::QuadraticModel& m) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  return {.parameter = kInf, .magnitude = kInf, .snr = snr::snr_from_phi(m.dim, 0.0)};
}

}  // namespace wpg::detail

namespace wpg::snr {

/// Maximises the exact Gaussian SNR over sigma (docs/snr.md): with s = sqrt(e^2 + sigma_v^2),
/// sigma*^2 = 2 s / (|h| sqrt((N+2)(N+4))) and
/// phi* = (|h| s sqrt((N+2)(N+4)) + h e (N+2)) / |g|^2.
inline Optimum optimal_gaussian(const QuadraticModel& m) {
  m.validate();
  if (m.curvature == 0.0)
    return detail::optimum_without_curvature(m);
  const double n = static_cast<double>(m.dim);
  const double s = detail::error_scale(m);
  const double h = m.curvature;
  const double root = std::sqrt((n + 2.0) * (n + 4.0));
  const double sigma = std::sqrt(2.0 * s / (std::abs(h) * root));
  const double phi = std::max(0.0, (std::abs(h) * s * root + h * m.baseline_error * (n + 2.0)) /
                                       (m.gradient_norm * m.gradient_norm));
  return {.parameter = sigma, .magnitude = sigma * std::sqrt(n), .snr = snr_from_phi(m.dim, phi)};
}

/// Maximises the exact shell SNR over r (docs/snr.md): with s = sqrt(e^2 + sigma_v^2),
/// r*^2 = 2 s / |h| and phi* = (N + 2)(|h| s + h e) / |g|^2.
inline Optimum optimal_shell(const QuadraticModel& m) {
  m.validate();
  if (m.curvature == 0.0)
    return detail::optimum_without_curvature(m);
  const double n = static_cast<double>(m.dim);
  const double s = detail::error_scale(m);
  const double h = m.curvature;
  const double radius = std::sqrt(2.0 * s / std::abs(h));
  const double phi = std::max(0.0, (n + 2.0) * (std::abs(h) * s + h * m.baseline_error) /
                                       (m.gradient_norm * m.gradient_norm));
  return {.parameter = radius, .magnitude = radius, .snr = snr_from_phi(m.dim, phi)};
}

}  // namespace wpg::snr
