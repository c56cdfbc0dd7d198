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

}  // namespace wpg
