/// @file
/// @brief The shell distribution of paper sec. 4.2: uniform direction, fixed magnitude.
#pragma once

#include <istream>
#include <ostream>
#include <random>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/sampling/sampler.hpp>

namespace wpg {

/// z = r u with u uniform on the unit sphere S^(N-1) (paper sec. 4.2). The direction is a
/// normalised standard Gaussian vector, which is exactly uniform by rotational symmetry; |z| = r
/// to rounding. Stateless between draws.
template <int N = Dynamic>
class ShellSampler {
 public:
  static constexpr int Dim = N;

  /// Fixed dimension N. Throws InvalidArgument unless radius is finite and > 0.
  explicit ShellSampler(double radius) requires(N != Dynamic) : ShellSampler(N, radius) {}

  /// Runtime dimension `dim` (which must equal N when N is fixed).
  ShellSampler(Index dim, double radius) : m_dim(dim), m_radius(radius) {
    detail::require_sampler_dim<N>("ShellSampler", dim);
    detail::require_positive("ShellSampler", "radius", radius);
  }

  Index dim() const noexcept { return m_dim; }
  double radius() const noexcept { return m_radius; }
  /// E[z_i^2] = r^2 / N.
  double component_variance() const noexcept {
    return m_radius * m_radius / static_cast<double>(m_dim);
  }
  /// sqrt(E|z|^2) = r.
  double rms_magnitude() const noexcept { return m_radius; }

  template <std::uniform_random_bit_generator G>
  void draw(G& rng, Vector<N>& out) const {
    out.resize(m_dim);
    double norm = 0.0;
    do {  // a zero Gaussian vector has probability ~2^-53 per draw in one dimension, 0 otherwise
      detail::fill_standard_normal(rng, out);
      norm = out.norm();
    } while (norm == 0.0);
    out *= m_radius / norm;
  }

  /// Convenience form of draw(). Allocates when N is dynamic.
  template <std::uniform_random_bit_generator G>
  Vector<N> operator()(G& rng) const {
    Vector<N> z;
    draw(rng, z);
    return z;
  }

  void save(std::ostream&) const {}
  void load(std::istream&) {}

 private:
  Index m_dim;
  double m_radius;
};

static_assert(Sampler<ShellSampler<5>>);
static_assert(Sampler<ShellSampler<>>);

}  // namespace wpg
