/// @file
/// @brief Isotropic Gaussian perturbations, z ~ N(0, sigma^2 I).
#pragma once

#include <cmath>
#include <istream>
#include <ostream>
#include <random>
#include <string>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/sampling/sampler.hpp>

namespace wpg {

/// z ~ N(0, sigma^2 I) in N dimensions (paper sec. 4.1). Stateless between draws.
template <int N = Dynamic>
class GaussianSampler {
 public:
  static constexpr int Dim = N;

  /// Fixed dimension N. Throws InvalidArgument unless sigma is finite and > 0.
  explicit GaussianSampler(double sigma) requires(N != Dynamic) : GaussianSampler(N, sigma) {}

  /// Runtime dimension `dim` (which must equal N when N is fixed).
  GaussianSampler(Index dim, double sigma) : m_dim(dim), m_sigma(sigma) {
    detail::require_sampler_dim<N>("GaussianSampler", dim);
    detail::require_positive("GaussianSampler", "sigma", sigma);
  }

  Index dim() const noexcept { return m_dim; }
  double sigma() const noexcept { return m_sigma; }
  /// E[z_i^2] = sigma^2.
  double component_variance() const noexcept { return m_sigma * m_sigma; }
  /// sqrt(E|z|^2) = sigma sqrt(N), the magnitude to compare with a shell radius.
  double rms_magnitude() const noexcept { return m_sigma * std::sqrt(static_cast<double>(m_dim)); }

  template <std::uniform_random_bit_generator G>
  void draw(G& rng, Vector<N>& out) const {
    out.resize(m_dim);
    detail::fill_standard_normal(rng, out);
    out *= m_sigma;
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
  double m_sigma;
};

static_assert(Sampler<GaussianSampler<5>>);
static_assert(Sampler<GaussianSampler<>>);

}  // namespace wpg
