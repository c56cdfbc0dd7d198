/// @file
/// @brief The Policy concept: what the Learner needs from a parameterised stroke.
#pragma once

#include <concepts>

#include <wpg/core/types.hpp>

namespace wpg {

/// One period of a periodic trajectory z(t) [m] with its exact peaks, which the safety envelope
/// checks before the trajectory is sampled and sent to a rig:
/// - `z(t)`: the position at time t, periodic in t;
/// - `z.period()`: the period T [s];
/// - `z.amplitude()`, `z.peak_velocity()`, `z.peak_acceleration()`: the exact peaks of |z|, |z'|
///   and |z''| over a period (not those of a sampling of it).
/// StrokeWaveform is the first model.
template <class W>
concept PeriodicWaveform = std::copy_constructible<W> && requires(const W& z, double t) {
  { z(t) } -> std::convertible_to<double>;
  { z.period() } -> std::convertible_to<double>;
  { z.amplitude() } -> std::convertible_to<double>;
  { z.peak_velocity() } -> std::convertible_to<double>;
  { z.peak_acceleration() } -> std::convertible_to<double>;
};

/// A policy maps a parameter vector of its own dimension to what a periodic rig plays:
/// - `P::Parameters`: the parameter vector, `wpg::Vector<N>` with a fixed N or `wpg::Dynamic`;
/// - `policy.dimension()`: its number of parameters;
/// - `policy.waveform(w)`: the PeriodicWaveform for parameters w. It throws InvalidArgument for
///   parameters that describe no stroke at all (not finite, or of the wrong size); a stroke that
///   is merely too violent is the envelope's business, not the policy's.
/// SymmetricStroke, the paper's 13-knot stroke, is the first model.
template <class P>
concept Policy = std::copy_constructible<P> &&
    requires(const P& policy, const typename P::Parameters& w) {
  { policy.dimension() } -> std::convertible_to<Index>;
  { policy.waveform(w) } -> PeriodicWaveform;
};

}  // namespace wpg
