/// @file
/// @brief ZeroPhaseLowPass: a forward-backward Butterworth low-pass, as scipy.signal.filtfilt.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include <Eigen/Core>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>

namespace wpg {

/// Parameters of ZeroPhaseLowPass. See docs/reward.md, "The filter".
struct ZeroPhaseLowPassParams {
  /// Order N of the Butterworth filter of each pass, in [1, 8]. The forward-backward filter has
  /// twice this order and an amplitude response |H|^2.
  int order = 4;
  /// Cutoff f_c [Hz]: the -3 dB point of one pass, so the -6 dB point (gain 1/2) of the
  /// forward-backward filter. Must be in (0, sample_rate_hz / 2).
  double cutoff_hz = 20.0;
  /// Sampling rate f_s [Hz] of the signals the filter is applied to (uniform sampling).
  double sample_rate_hz = 1000.0;
  /// Length of the odd extension added at each end before filtering. A negative value selects
  /// ceil(6 f_s / f_c), six periods of the cutoff, long enough for the start-up transient to
  /// decay below 1e-6 of the signal (scipy's default, 3 (N + 1), is far shorter and lets a slope
  /// at the ends ring). The length used is always capped at n - 1 for an n-sample signal.
  int pad_samples = -1;

  /// Throws InvalidArgument naming the first bad field.
  void validate() const {
    constexpr const char* kWho = "ZeroPhaseLowPass";
    if (order < 1 || order > 8)
      detail::fail(kWho, "order", "in [1, 8]", order);
    detail::require_positive(kWho, "sample_rate_hz", sample_rate_hz);
    if (!(cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate_hz)) {
      detail::fail(
          kWho, "cutoff_hz",
          "in (0, sample_rate_hz / 2) = (0, " + detail::to_text(0.5 * sample_rate_hz) + ")",
          cutoff_hz);
    }
  }
};

/// Zero-phase low-pass filter: a digital Butterworth filter (bilinear transform with
/// pre-warping, as scipy.signal.butter) run forward, then backward, as scipy.signal.filtfilt
/// with padtype="odd" and steady-state initial conditions (lfilter_zi):
///
/// 1. the signal is extended at each end by its odd reflection about the end sample,
///    2 x_0 - x_k, so that value and slope continue smoothly;
/// 2. each pass starts in the steady state of a constant input equal to its first sample, so a
///    constant signal passes unchanged and nothing rings at the ends;
/// 3. the padding is removed.
///
/// The amplitude response is |H(e^{jw})|^2 = 1 / (1 + (tan(pi f / f_s) / tan(pi f_c / f_s))^(2N))
/// with zero phase. The filter is a cascade of second-order sections, each normalised to unit DC
/// gain; its coefficients are computed once, in the constructor. apply() allocates only when a
/// signal is longer than every signal before it.
class ZeroPhaseLowPass {
 public:
  using Params = ZeroPhaseLowPassParams;

  /// Throws InvalidArgument if `params` is invalid.
  explicit ZeroPhaseLowPass(const Params& params = {}) : m_params(params) {
    m_params.validate();
    design();
  }

  const Params& params() const noexcept { return m_params; }

  /// Number of padding samples used at each end for an n-sample signal.
  Index pad_length(Index n) const noexcept {
    const Index wanted =
        m_params.pad_samples >= 0
            ? Index{m_params.pad_samples}
            : static_cast<Index>(std::ceil(6.0 * m_params.sample_rate_hz / m_params.cutoff_hz));
    return std::min(wanted, n - 1);
  }

  /// Filters `in` into `out` (same length, at least 2 samples; `out` may alias `in`).
  /// Throws InvalidArgument on a length mismatch or a signal shorter than 2 samples.
  void apply(const Eigen::Ref<const Eigen::VectorXd>& in, Eigen::Ref<Eigen::VectorXd> out) {
    constexpr const char* kWho = "ZeroPhaseLowPass";
    const Index n = in.size();
    if (n < 2)
      detail::fail(kWho, "signal length", ">= 2 samples", n);
    if (out.size() != n) {
      detail::fail(kWho, "output length", "equal to the input length " + std::to_string(n),
                   out.size());
    }
    const Index pad = pad_length(n);
    const Index m = n + 2 * pad;
    if (m_buffer.size() < m)
      m_buffer.resize(m);
    double* buf = m_buffer.data();
    // Odd extension about each end sample (scipy.signal._arraytools.odd_ext).
    for (Index k = 0; k < pad; ++k)
      buf[k] = 2.0 * in(0) - in(pad - k);
    for (Index i = 0; i < n; ++i)
      buf[pad + i] = in(i);
    for (Index k = 0; k < pad; ++k)
      buf[pad + n + k] = 2.0 * in(n - 1) - in(n - 2 - k);
    for (int s = 0; s < m_sections; ++s)
      run_section(m_sos[static_cast<std::size_t>(s)], buf, m, 1);
    for (int s = 0; s < m_sections; ++s) {
      run_section(m_sos[static_cast<std::size_t>(s)], buf + m - 1, m, -1);
    }
    for (Index i = 0; i < n; ++i)
      out(i) = buf[pad + i];
  }

 private:
  /// One second-order section, transposed direct form II, a0 = 1:
  /// y = b0 x + s1, s1 <- b1 x - a1 y + s2, s2 <- b2 x - a2 y.
  struct Section {
    double b0, b1, b2, a1, a2;
  };

  /// Runs one section in place over m samples starting at `first`, stepping by `step` (+1
  /// forward, -1 backward), from the steady state of a constant input equal to the first sample.
  static void run_section(const Section& c, double* first, Index m, Index step) noexcept {
    // Unit DC gain (b0 + b1 + b2 = 1 + a1 + a2) makes the steady state for input u:
    // y = u, s1 = (1 - b0) u, s2 = (b2 - a2) u.
    const double u = first[0];
    double s1 = (1.0 - c.b0) * u;
    double s2 = (c.b2 - c.a2) * u;
    double* p = first;
    for (Index i = 0; i < m; ++i, p += step) {
      const double x = *p;
      const double y = c.b0 * x + s1;
      s1 = c.b1 * x - c.a1 * y + s2;
      s2 = c.b2 * x - c.a2 * y;
      *p = y;
    }
  }

  /// Analog Butterworth poles p_k = exp(i pi (2k + N + 1) / (2N)), scaled by the pre-warped
  /// cutoff and mapped by the bilinear transform z = (1 + q) / (1 - q), q = tan(pi f_c / f_s) p_k.
  /// Zeros are all at z = -1. Each conjugate pair gives one section; an odd N adds a first-order
  /// section for the real pole p = -1.
  void design() {
    const int n = m_params.order;
    const double warped = std::tan(std::numbers::pi * m_params.cutoff_hz / m_params.sample_rate_hz);
    m_sections = 0;
    for (int k = 0; k < n / 2; ++k) {
      const double angle = std::numbers::pi * (2.0 * k + n + 1.0) / (2.0 * n);
      const std::complex<double> q = warped * std::polar(1.0, angle);
      const std::complex<double> zp = (1.0 + q) / (1.0 - q);
      const double a1 = -2.0 * zp.real();
      const double a2 = std::norm(zp);
      const double g = (1.0 + a1 + a2) / 4.0;  // unit gain at z = 1
      m_sos[static_cast<std::size_t>(m_sections++)] = Section{g, 2.0 * g, g, a1, a2};
    }
    if (n % 2 == 1) {
      const double zp = (1.0 - warped) / (1.0 + warped);
      const double g = (1.0 - zp) / 2.0;
      m_sos[static_cast<std::size_t>(m_sections++)] = Section{g, g, 0.0, -zp, 0.0};
    }
  }

  Params m_params;
  std::array<Section, 4> m_sos{};
  int m_sections = 0;
  Eigen::VectorXd m_buffer;
};

}  // namespace wpg
