/// @file
/// @brief The exact peaks of a smooth half-wave-symmetric waveform given in closed form, and the
/// SmoothWaveform base of the waveforms that are not splines (FourierStroke, BaseWaveformStroke).
#pragma once

#include <algorithm>
#include <cmath>

namespace wpg::detail {

/// The peak of |g| over a period, for a smooth g of period T with |g| of period T/2 (the
/// waveform of a half-wave-symmetric stroke, z(t + T/2) = -z(t), or any of its derivatives),
/// given g and its derivative g' in closed form. The interior peaks of |g| are roots of g':
/// [0, T/2] is cut into `cells` equal cells, every cell in which g' changes sign is bisected to
/// the last bit of t, and the peak is the largest |g| at those roots and at the cell ends. At a
/// root the value is stationary, so a root found to the last bit gives the peak to rounding.
/// The result is exact whenever no cell holds two roots of g' (a cell at most 1/(8 n) of the
/// period for n the highest harmonic of g is far below the spacing of its stationary points);
/// a cell with two roots contributes the larger of its end values instead.
template <class G, class DG>
double smooth_peak(const G& g, const DG& dg, double period, int cells) {
  const double half = 0.5 * period;
  double peak = std::abs(g(0.0));
  double a = 0.0;
  double da = dg(a);
  for (int i = 1; i <= cells; ++i) {
    const double b = half * i / cells;
    const double db = dg(b);
    peak = std::max(peak, std::abs(g(b)));
    if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
      double lo = a, hi = b, dlo = da;
      for (;;) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi)
          break;
        const double dmid = dg(mid);
        if (dmid == 0.0) {
          lo = hi = mid;
          break;
        }
        if ((dmid < 0.0) == (dlo < 0.0)) {
          lo = mid;
          dlo = dmid;
        } else {
          hi = mid;
        }
      }
      peak = std::max({peak, std::abs(g(lo)), std::abs(g(hi))});
    }
    a = b;
    da = db;
  }
  return peak;
}

/// What the closed-form waveforms (FourierWaveform, BaseWaveform) share: z(t) and its first two
/// derivatives from Derived's `derivative(t, d)`, d = 0..3, and their exact peaks, found once by
/// smooth_peak() and scaled with z. Derived calls find_peaks() once its coefficients are set.
template <class Derived>
class SmoothWaveform {
 public:
  double operator()(double t) const noexcept { return self().derivative(t, 0); }
  double velocity(double t) const noexcept { return self().derivative(t, 1); }
  double acceleration(double t) const noexcept { return self().derivative(t, 2); }

  double period() const noexcept { return m_period; }
  /// Exact peak |z| [m].
  double amplitude() const noexcept { return m_peaks[0]; }
  /// Exact peak |z'| [m/s].
  double peak_velocity() const noexcept { return m_peaks[1]; }
  /// Exact peak |z''| [m/s^2].
  double peak_acceleration() const noexcept { return m_peaks[2]; }

 protected:
  explicit SmoothWaveform(double period_s) noexcept : m_period(period_s) {}

  /// The peaks of z, z' and z'' by smooth_peak() with `cells` cells per half period.
  void find_peaks(int cells) {
    for (int d = 0; d < 3; ++d) {
      m_peaks[d] =
          smooth_peak([&](double t) { return self().derivative(t, d); },
                      [&](double t) { return self().derivative(t, d + 1); }, m_period, cells);
    }
  }

  /// The peaks of z scaled by s.
  void scale_peaks(double s) noexcept {
    for (double& peak : m_peaks)
      peak *= std::abs(s);
  }

  double m_period;

 private:
  const Derived& self() const noexcept { return static_cast<const Derived&>(*this); }
  double m_peaks[3] = {};
};

}  // namespace wpg::detail
