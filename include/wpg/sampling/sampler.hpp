/// @file
/// @brief The Sampler concept: what WeightPerturbation and the SNR estimators need of a
/// perturbation distribution.
#pragma once

#include <concepts>
#include <istream>
#include <ostream>
#include <string_view>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>

namespace wpg {

/// A perturbation distribution over R^dim.
///
/// - `S::Dim` is the compile-time dimension, or `Eigen::Dynamic`;
/// - `draw(rng, out)` writes one draw into `out` without allocating (a dynamic `out` is resized
///   only if its size differs), for any std::uniform_random_bit_generator;
/// - `component_variance()` is E[z_i^2], equal for every i (all wpg samplers are isotropic), so
///   E[z z^T] = component_variance() * I and the mean WP update is
///   -eta * component_variance() * grad J (paper eq. (4));
/// - `save(os)` / `load(is)` write and restore any state the sampler carries between draws.
template <class S>
concept Sampler = requires(S s, const S cs, Rng& rng, Vector<S::Dim>& out, std::ostream& os,
                           std::istream& is) {
  { S::Dim } -> std::convertible_to<int>;
  { cs.dim() } -> std::convertible_to<Index>;
  { cs.component_variance() } -> std::convertible_to<double>;
  s.draw(rng, out);
  cs.save(os);
  s.load(is);
};

namespace detail {

/// The dimension check every sampler constructor makes: dim >= 1, and dim == N when N is fixed.
template <int N>
void require_sampler_dim(std::string_view sampler, Index dim) {
  if (dim < 1 || (N != Dynamic && dim != N)) {
    fail(sampler, "dim", N == Dynamic ? ">= 1" : "equal to N", dim);
  }
}

}  // namespace detail
}  // namespace wpg
