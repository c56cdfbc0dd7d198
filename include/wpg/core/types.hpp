/// @file
/// @brief Vector aliases used throughout wpg. All quantities are SI unless a name says otherwise.
#pragma once

#include <Eigen/Core>

namespace wpg {

/// Column vector of doubles. `N = Eigen::Dynamic` works everywhere; fixed N is the fast path
/// and never allocates.
template <int N>
using Vector = Eigen::Matrix<double, N, 1>;

/// Size type of Eigen objects (signed).
using Index = Eigen::Index;

inline constexpr int Dynamic = Eigen::Dynamic;

namespace detail {

/// The Euclidean norm |v| at any finite scale. v.norm() sums the squares, which overflows beyond
/// |v| ~ 1e154 and loses bits to underflow below ~1e-154; there (outside 2^-450 .. 2^450) this
/// takes Eigen's stableNorm() instead, and everywhere else norm(), bit for bit.
template <class Derived>
double safe_norm(const Eigen::MatrixBase<Derived>& v) {
  const double norm = v.norm();
  return norm >= 0x1p-450 && norm <= 0x1p450 ? norm : v.stableNorm();
}

}  // namespace detail

}  // namespace wpg
