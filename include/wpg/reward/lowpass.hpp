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
  /// ceil(6 f_s / f_c), six periods of the cutoff. Over it the start-up transient decays with the
  /// slowest pole, by about exp(-12 pi sin(pi / 2N)): below 1e-6 of its initial size for
  /// order N <= 4 (5.6e-7 at N = 4), but only to 8.9e-6 at N = 5 and 6.5e-4 at N = 8 (the
  /// digital poles at f_c = 20 Hz, f_s = 1 kHz); higher orders need a longer pad for the same
  /// accuracy. scipy's default, 3 (N + 1), is far shorter and lets a slope at the ends ring.
  /// The length used is always capped at n - 1 for an n-sample signal.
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

  /// Filters each column of `in` (a signal; a VectorXd is one column) into the same column of
  /// `out`, which has the same shape and may alias `in`. Signals need at least 2 samples.
  /// Columns are filtered three at a time with their recursions interleaved, which is faster
  /// than one by one. Throws InvalidArgument on a shape mismatch or too short a signal.
  void apply(const Eigen::Ref<const Eigen::MatrixXd>& in, Eigen::Ref<Eigen::MatrixXd> out) {
    check_lengths(in.rows(), out.rows());
    if (out.cols() != in.cols()) {
      detail::fail("ZeroPhaseLowPass", "output columns",
                   "equal to the input columns " + std::to_string(in.cols()), out.cols());
    }
    const Index n = in.rows();
    Index j = 0;
    for (; j + 3 <= in.cols(); j += 3) {
      run<3>({in.col(j).data(), in.col(j + 1).data(), in.col(j + 2).data()},
             {out.col(j).data(), out.col(j + 1).data(), out.col(j + 2).data()}, n);
    }
    for (; j < in.cols(); ++j)
      run<1>({in.col(j).data()}, {out.col(j).data()}, n);
  }

 private:
  /// One second-order section, direct form II, a0 = 1:
  /// w_n = x_n - a1 w_{n-1} - a2 w_{n-2}, y_n = b0 w_n + b1 w_{n-1} + b2 w_{n-2}.
  /// Its recursion carries one multiply-add per sample (the a2 term is off the critical path),
  /// so a cascade of such sections runs faster than in transposed form.
  struct Section {
    double b0, b1, b2, a1, a2;
  };

  static void check_lengths(Index n, Index n_out) {
    constexpr const char* kWho = "ZeroPhaseLowPass";
    if (n < 2)
      detail::fail(kWho, "signal length", ">= 2 samples", n);
    if (n_out != n) {
      detail::fail(kWho, "output length", "equal to the input length " + std::to_string(n), n_out);
    }
  }

  /// Filters C signals of n samples, interleaved in one buffer of (n + 2 pad) rows of C values:
  /// odd extension, forward pass, backward pass, then the padding is dropped.
  template <int C>
  void run(const std::array<const double*, C>& in, const std::array<double*, C>& out, Index n) {
    const Index pad = pad_length(n);
    const Index m = n + 2 * pad;
    if (m_buffer.size() < m * C)
      m_buffer.resize(m * C);
    double* buf = m_buffer.data();
    for (int c = 0; c < C; ++c) {
      const double* x = in[static_cast<std::size_t>(c)];
      // Odd extension about each end sample (scipy.signal._arraytools.odd_ext).
      for (Index k = 0; k < pad; ++k)
        buf[k * C + c] = 2.0 * x[0] - x[pad - k];
      for (Index i = 0; i < n; ++i)
        buf[(pad + i) * C + c] = x[i];
      for (Index k = 0; k < pad; ++k)
        buf[(pad + n + k) * C + c] = 2.0 * x[n - 1] - x[n - 2 - k];
    }
    // The section count is a template argument so that the states stay in registers.
    switch (m_sections) {
      case 1:
        forward_backward<C, 1>(buf, m);
        break;
      case 2:
        forward_backward<C, 2>(buf, m);
        break;
      case 3:
        forward_backward<C, 3>(buf, m);
        break;
      default:
        forward_backward<C, 4>(buf, m);
        break;
    }
    for (int c = 0; c < C; ++c) {
      double* y = out[static_cast<std::size_t>(c)];
      for (Index i = 0; i < n; ++i)
        y[i] = buf[(pad + i) * C + c];
    }
  }

  /// Runs the cascade in place over m rows starting at `first`, stepping by `step` values, from
  /// the steady state of a constant input equal to the first row: with unit DC gain every
  /// section then sees input u and holds w_{n-1} = w_{n-2} = u / (1 + a1 + a2).
  template <int C, int S>
  void forward_backward(double* buf, Index m) const noexcept {
    pass<C, S>(buf, m, C);
    pass<C, S>(buf + (m - 1) * C, m, -C);
  }

  template <int C, int S>
  void pass(double* first, Index m, Index step) const noexcept {
    constexpr auto sections = static_cast<std::size_t>(S);
    std::array<std::array<double, C>, S> w1{};  // w_{n-1} per section and channel
    std::array<std::array<double, C>, S> w2{};  // w_{n-2}
    for (std::size_t s = 0; s < sections; ++s) {
      for (std::size_t c = 0; c < C; ++c) {
        w1[s][c] = first[c] / (1.0 + m_sos[s].a1 + m_sos[s].a2);
        w2[s][c] = w1[s][c];
      }
    }
    double* p = first;
    for (Index i = 0; i < m; ++i, p += step) {
      std::array<double, C> v;
      for (std::size_t c = 0; c < C; ++c)
        v[c] = p[c];
      for (std::size_t s = 0; s < sections; ++s) {
        const Section& q = m_sos[s];
        for (std::size_t c = 0; c < C; ++c) {
          const double w = (v[c] - q.a2 * w2[s][c]) - q.a1 * w1[s][c];
          v[c] = q.b0 * w + q.b1 * w1[s][c] + q.b2 * w2[s][c];
          w2[s][c] = w1[s][c];
          w1[s][c] = w;
        }
      }
      for (std::size_t c = 0; c < C; ++c)
        p[c] = v[c];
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
