/// @file
/// @brief The AskTellOptimizer concept: what the Learner needs from an optimiser.
#pragma once

#include <concepts>
#include <istream>
#include <ostream>
#include <type_traits>

#include <wpg/core/random.hpp>

namespace wpg {

/// An ask/tell optimiser over a parameter vector w, as WeightPerturbation is:
/// - `o.parameters()`: the current w;
/// - `o.ask(rng)`: the candidate to evaluate next, drawing from the caller's generator; asking
///   again before a tell returns the same candidate;
/// - `o.try_tell(value)`: applies the measured value of the pending candidate; false, with
///   nothing changed, for a value it cannot use (not finite, or an update that would not be);
/// - `o.discard()`: drops the pending candidate without an update (a rejected or failed trial);
/// - `o.last_baseline()`: the baseline b of the last update, for the trial log;
/// - `o.save(os)` / `o.load(is)`: the whole state as exact text, for the checkpoint (load throws
///   FormatError on corrupt text and changes nothing).
template <class O>
concept AskTellOptimizer = std::copyable<O> &&
    requires(O& o, const O& co, Rng& rng, double value, std::ostream& os, std::istream& is) {
  { o.ask(rng) } -> std::convertible_to<const std::remove_cvref_t<decltype(co.parameters())>&>;
  { o.try_tell(value) } -> std::same_as<bool>;
  o.discard();
  { co.last_baseline() } -> std::convertible_to<double>;
  co.save(os);
  o.load(is);
};

/// The parameter vector type of an optimiser.
template <AskTellOptimizer O>
using OptimizerParameters = std::remove_cvref_t<decltype(std::declval<const O&>().parameters())>;

}  // namespace wpg
