/// @file
/// @brief The weight-perturbation update of paper eq. (2) as an ask/tell object.
#pragma once

#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <optional>
#include <ostream>
#include <random>
#include <string>
#include <utility>

#include <wpg/baseline/baseline.hpp>
#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/learning/optimizer.hpp>
#include <wpg/sampling/gaussian_sampler.hpp>
#include <wpg/sampling/sampler.hpp>
#include <wpg/sampling/shell_sampler.hpp>

namespace wpg {

/// Whether the told values are a cost to minimise or a reward to maximise.
enum class Goal { minimize, maximize };

/// Parameters of WeightPerturbation. Every field has a default; `validate()` names the bad one.
template <int N = Dynamic>
struct WeightPerturbationParams {
  /// eta > 0 in dw = -eta (J(w+z) - b) z.
  double learning_rate = 0.1;
  /// Minimize a cost (dw = -eta (J - b) z) or maximise a reward (dw = +eta (J - b) z).
  Goal goal = Goal::minimize;
  /// Cap on |dw| (Euclidean norm): a longer step is shortened to this length. Infinity disables.
  double max_step_norm = std::numeric_limits<double>::infinity();
  /// If > 0, w is rescaled to this norm at construction and after every update. Use it for
  /// scale-invariant policies such as SymmetricStroke, where only the direction of w matters and
  /// the WP update would otherwise grow |w| (each step is mostly orthogonal to w), shrinking the
  /// perturbation relative to w. 0 disables.
  double fixed_norm = 0.0;
  /// Optional box bounds on w, applied by projection (clamping) after every update and after
  /// `fixed_norm`. They constrain w, not the candidate w + z, so the sampling stays unbiased.
  std::optional<Vector<N>> lower_bound = std::nullopt;
  std::optional<Vector<N>> upper_bound = std::nullopt;
  /// Decay gamma in [0, 1) of the eligibility trace of paper sec. 6.3: e <- gamma e + z at every
  /// update, and dw = +-eta (J - b) e. 0: e = z, exactly the update without a trace.
  double trace_decay = 0.0;

  /// Throws InvalidArgument naming the first bad field. `dim` is the dimension of w.
  void validate(Index dim) const {
    constexpr const char* kWho = "WeightPerturbationParams";
    detail::require_positive(kWho, "learning_rate", learning_rate);
    if (!(max_step_norm > 0.0))
      detail::fail(kWho, "max_step_norm", "> 0 (or infinity)", max_step_norm);
    detail::require_non_negative(kWho, "fixed_norm", fixed_norm);
    if (!(trace_decay >= 0.0 && trace_decay < 1.0))
      detail::fail(kWho, "trace_decay", "in [0, 1)", trace_decay);
    for (const auto* bound : {&lower_bound, &upper_bound}) {
      if (!*bound)
        continue;
      const char* name = bound == &lower_bound ? "lower_bound" : "upper_bound";
      if ((*bound)->size() != dim) {
        detail::fail(kWho, std::string(name) + " size", "the dimension " + std::to_string(dim),
                     (*bound)->size());
      }
      for (Index i = 0; i < dim; ++i) {
        if (std::isnan((**bound)(i))) {
          detail::fail(kWho, std::string(name) + "[" + std::to_string(i) + "]", "a number",
                       (**bound)(i));
        }
      }
    }
    if (lower_bound && upper_bound) {
      for (Index i = 0; i < dim; ++i) {
        if (!((*lower_bound)(i) <= (*upper_bound)(i))) {
          detail::fail(
              kWho, "lower_bound[" + std::to_string(i) + "]",
              "<= upper_bound[" + std::to_string(i) + "] = " + detail::to_text((*upper_bound)(i)),
              (*lower_bound)(i));
        }
      }
    }
  }
};

/// Weight perturbation (Jabri & Flower, 1992; paper sec. 4.1) as an ask/tell optimiser:
///
///     auto z = wp.ask(rng);      // the candidate w + z to evaluate
///     wp.tell(J_measured);       // dw = -eta (J(w+z) - b) z, or +eta (...) for a reward
///
/// `ask()` is idempotent until the matching `tell()`: asking again returns the same candidate
/// without drawing, so a trial that failed on the rig can simply be retried. With a baseline whose
/// `evaluates_center` is true, every update takes two evaluations: `ask()` first returns w itself
/// (its value becomes b), then w + z.
///
/// The whole state (w, the pending perturbation, the baseline, the sampler and the counters)
/// is a value: copy the object to snapshot it, or `save()`/`load()` it as exact text. Nothing
/// allocates in ask/tell when N is fixed.
template <Sampler S, Baseline B = MovingAverageBaseline>
class WeightPerturbation {
 public:
  static constexpr int Dim = S::Dim;
  using VectorType = Vector<Dim>;
  using Params = WeightPerturbationParams<Dim>;

  /// What the pending candidate is.
  enum class Pending : std::uint8_t { none = 0, center = 1, perturbed = 2 };

  /// Throws InvalidArgument if the parameters are invalid, w0 is not finite or its size differs
  /// from the sampler's, w0 is zero while `fixed_norm` is set, or w0 lies outside the bounds.
  WeightPerturbation(VectorType w0, S sampler, Params params = {}, B baseline = B{})
      : m_sampler(std::move(sampler)),
        m_baseline(std::move(baseline)),
        m_params(std::move(params)),
        m_w(std::move(w0)) {
    constexpr const char* kWho = "WeightPerturbation";
    if (m_w.size() != m_sampler.dim()) {
      detail::fail(kWho, "w0 size", "the sampler dimension " + std::to_string(m_sampler.dim()),
                   m_w.size());
    }
    m_params.validate(m_w.size());
    detail::require_all_finite(kWho, "w0", m_w);
    if (m_params.fixed_norm > 0.0) {
      const double norm = detail::safe_norm(m_w);
      if (norm == 0.0)
        detail::fail(kWho, "w0 norm", "> 0 when fixed_norm is set", 0.0);
      m_w *= m_params.fixed_norm / norm;
    }
    if (const Index i = first_out_of_bounds(m_w); i >= 0)
      detail::fail(kWho, "w0[" + std::to_string(i) + "]", "within the bounds", m_w(i));
    m_z.setZero(m_w.size());
    m_candidate = m_w;
    m_step.setZero(m_w.size());
    m_trace.setZero(m_w.size());
    m_next_trace.setZero(m_w.size());
  }

  /// The candidate to evaluate next: w + z, or w when the baseline needs J(w) first.
  template <std::uniform_random_bit_generator G>
  const VectorType& ask(G& rng) {
    if (m_pending != Pending::none)
      return m_candidate;
    if constexpr (B::evaluates_center) {
      if (!m_center_done) {
        m_candidate = m_w;
        m_pending = Pending::center;
        return m_candidate;
      }
    }
    m_sampler.draw(rng, m_z);
    m_candidate = m_w + m_z;
    m_pending = Pending::perturbed;
    return m_candidate;
  }

  /// Reports the measured value J of the pending candidate and applies the update.
  /// Throws InvalidArgument for a non-finite value, or one so large that the updated w would not
  /// be finite (or, with `fixed_norm`, not normalisable), and LogicError without a pending ask();
  /// in all these cases nothing changes and the candidate stays pending.
  void tell(double value) {
    if (try_tell(value))
      return;
    constexpr const char* kPending =
        "; the candidate is still pending, so re-evaluate it or discard the trial";
    if (!std::isfinite(value)) {
      throw InvalidArgument("WeightPerturbation::tell: value must be finite (got " +
                            detail::to_text(value) + ")" + kPending);
    }
    throw InvalidArgument("WeightPerturbation::tell: value " + detail::to_text(value) +
                          " gives an update that is not finite with learning_rate " +
                          detail::to_text(m_params.learning_rate) +
                          "; scale J or the learning rate down, or set max_step_norm" + kPending);
  }

  /// tell() for a value that may be unusable, as an outcome rather than an error: false, with
  /// nothing changed and the candidate still pending, for a value that is not finite or gives an
  /// update that is not. Throws LogicError without a pending ask().
  [[nodiscard]] bool try_tell(double value) {
    if (m_pending == Pending::none) {
      throw LogicError("WeightPerturbation::tell: no pending candidate; call ask() first");
    }
    if (!std::isfinite(value))
      return false;
    if constexpr (B::evaluates_center) {
      if (m_pending == Pending::center) {
        ++m_trials;
        m_baseline.observe_center(value);
        m_center_done = true;
        m_pending = Pending::none;
        return true;
      }
    }
    const double baseline = m_baseline.value().value_or(value);
    const double sign = m_params.goal == Goal::minimize ? -1.0 : 1.0;
    double scale = sign * m_params.learning_rate * (value - baseline);  // paper eq. (2): scale z
    const bool traced = m_params.trace_decay > 0.0;
    if (traced)
      m_next_trace = m_params.trace_decay * m_trace + m_z;
    const VectorType& e = traced ? m_next_trace : m_z;  // the eligibility trace
    const double step_norm = std::abs(scale) * e.stableNorm();
    if (step_norm > m_params.max_step_norm)
      scale *= m_params.max_step_norm / step_norm;
    // The updated w goes into m_candidate (unused until the next ask()) so that a failure below
    // leaves every observable field as it was, without allocating.
    m_candidate = m_w + scale * e;
    if (!std::isfinite(step_norm) || !project(m_candidate)) {
      m_candidate = m_w + m_z;
      return false;
    }
    ++m_trials;
    m_center_done = false;
    m_last_baseline = baseline;
    m_step = scale * e;
    if (traced)
      m_trace = m_next_trace;
    m_w = m_candidate;
    m_baseline.observe(value);
    ++m_updates;
    m_pending = Pending::none;
    return true;
  }

  /// Drops the pending candidate without an update, for a trial that produced no usable value
  /// (a stroke rejected by a safety check, a NaN reward from a broken sensor). The next ask()
  /// draws a fresh perturbation; with an evaluating baseline, a dropped measurement of w is asked
  /// for again. Nothing else changes.
  void discard() noexcept { m_pending = Pending::none; }

  /// Replaces the sampler between updates, for a controller that tunes it from the trials
  /// (SnrTunedWeightPerturbation). Throws LogicError while a candidate is pending (its z was
  /// drawn from the old one), InvalidArgument for a sampler of another dimension.
  void set_sampler(S sampler) {
    if (m_pending != Pending::none)
      throw LogicError(
          "WeightPerturbation::set_sampler: a candidate is pending; tell or discard it");
    if (sampler.dim() != m_sampler.dim())
      detail::fail("WeightPerturbation::set_sampler", "dim", std::to_string(m_sampler.dim()),
                   sampler.dim());
    m_sampler = std::move(sampler);
  }
  /// Sets eta for the next updates, for a controller that normalises the reward
  /// (SnrTunedWeightPerturbation). Throws InvalidArgument unless it is finite and > 0.
  void set_learning_rate(double eta) {
    detail::require_positive("WeightPerturbation::set_learning_rate", "learning_rate", eta);
    m_params.learning_rate = eta;
  }

  /// The current parameters w.
  const VectorType& parameters() const noexcept { return m_w; }
  /// The most recent perturbation z (pending, or used by the last update).
  const VectorType& perturbation() const noexcept { return m_z; }
  /// The eligibility trace e after the last update (zero while trace_decay is 0).
  const VectorType& trace() const noexcept { return m_trace; }
  /// The step dw applied by the last update, after the cap (before projection).
  const VectorType& last_step() const noexcept { return m_step; }
  /// The baseline b used by the last update.
  double last_baseline() const noexcept { return m_last_baseline; }
  Pending pending() const noexcept { return m_pending; }
  /// Values told so far, including the evaluations of w for an evaluating baseline.
  std::uint64_t trials() const noexcept { return m_trials; }
  /// Updates applied so far.
  std::uint64_t updates() const noexcept { return m_updates; }
  const S& sampler() const noexcept { return m_sampler; }
  const B& baseline() const noexcept { return m_baseline; }
  const Params& params() const noexcept { return m_params; }

  /// Writes the whole state as exact plain text, one field per line.
  void save(std::ostream& os) const {
    os << "wpg.weight_perturbation 1\n";
    detail::write_vector(os, "w", m_w);
    detail::write_vector(os, "z", m_z);
    detail::write_vector(os, "last_step", m_step);
    if (m_params.trace_decay > 0.0)  // the text of a run without a trace is as before traces
      detail::write_vector(os, "trace", m_trace);
    detail::write_scalar(os, "last_baseline", m_last_baseline);
    detail::write_count(os, "pending", static_cast<std::uint64_t>(m_pending));
    detail::write_count(os, "center_done", m_center_done ? 1 : 0);
    detail::write_count(os, "trials", m_trials);
    detail::write_count(os, "updates", m_updates);
    m_sampler.save(os);
    m_baseline.save(os);
  }

  /// Restores a state written by save() into an object built with the same sampler, baseline and
  /// parameters. Throws FormatError on corrupt or mismatched text; the object is then unchanged.
  void load(std::istream& is) {
    WeightPerturbation next = *this;
    if (detail::read_count_field(is, "wpg.weight_perturbation") != 1) {
      throw FormatError("state: unsupported wpg.weight_perturbation version");
    }
    detail::read_vector(is, "w", next.m_w);
    detail::read_vector(is, "z", next.m_z);
    detail::read_vector(is, "last_step", next.m_step);
    if (m_params.trace_decay > 0.0)
      detail::read_vector(is, "trace", next.m_trace);
    next.m_last_baseline = detail::read_scalar(is, "last_baseline");
    const auto pending = detail::read_count_field(is, "pending");
    const auto center_done = detail::read_count_field(is, "center_done");
    next.m_trials = detail::read_count_field(is, "trials");
    next.m_updates = detail::read_count_field(is, "updates");
    next.m_sampler.load(is);
    next.m_baseline.load(is);
    // A baseline that never measures J(w) cannot be waiting for it or have it done.
    const bool center_fits =
        B::evaluates_center ||
        (pending != static_cast<std::uint64_t>(Pending::center) && center_done == 0);
    if (pending > 2 || center_done > 1 || !center_fits || !next.m_w.allFinite() ||
        !next.m_z.allFinite() || !next.m_step.allFinite() || !next.m_trace.allFinite() ||
        !std::isfinite(next.m_last_baseline) || first_out_of_bounds(next.m_w) >= 0) {
      throw FormatError("state: wpg.weight_perturbation holds values that do not fit this object");
    }
    next.m_pending = static_cast<Pending>(pending);
    next.m_center_done = center_done == 1;
    next.m_candidate =
        next.m_pending == Pending::perturbed ? VectorType(next.m_w + next.m_z) : next.m_w;
    *this = std::move(next);
  }

 private:
  /// The first index where `w` lies outside the box bounds, or -1.
  Index first_out_of_bounds(const VectorType& w) const {
    for (Index i = 0; i < w.size(); ++i) {
      if ((m_params.lower_bound && w(i) < (*m_params.lower_bound)(i)) ||
          (m_params.upper_bound && w(i) > (*m_params.upper_bound)(i))) {
        return i;
      }
    }
    return -1;
  }

  /// Projects `w` onto the constraints (`fixed_norm`, then the bounds). False, with `w`
  /// unspecified, when it cannot: `w` is not finite, or zero under `fixed_norm`.
  bool project(VectorType& w) const {
    if (!w.allFinite())
      return false;
    if (m_params.fixed_norm > 0.0) {
      const double norm = detail::safe_norm(w);
      if (!(norm > 0.0))
        return false;
      w *= m_params.fixed_norm / norm;
    }
    if (m_params.lower_bound)
      w = w.cwiseMax(*m_params.lower_bound);
    if (m_params.upper_bound)
      w = w.cwiseMin(*m_params.upper_bound);
    return true;
  }

  S m_sampler;
  B m_baseline;
  Params m_params;
  VectorType m_w;
  VectorType m_z;
  VectorType m_candidate;
  VectorType m_step;
  VectorType m_trace;       ///< the eligibility trace e
  VectorType m_next_trace;  ///< e after the pending update, kept until it succeeds
  double m_last_baseline = 0.0;
  Pending m_pending = Pending::none;
  bool m_center_done = false;
  std::uint64_t m_trials = 0;
  std::uint64_t m_updates = 0;
};

/// WP with shell sampling and a moving-average baseline: the paper's final configuration.
template <int N = Dynamic, Baseline B = MovingAverageBaseline>
using ShellWeightPerturbation = WeightPerturbation<ShellSampler<N>, B>;

/// WP with Gaussian sampling (the REINFORCE special case, paper sec. 4.1).
template <int N = Dynamic, Baseline B = MovingAverageBaseline>
using GaussianWeightPerturbation = WeightPerturbation<GaussianSampler<N>, B>;

static_assert(AskTellOptimizer<ShellWeightPerturbation<5>>);
static_assert(AskTellOptimizer<GaussianWeightPerturbation<Dynamic, EvaluatedBaseline>>);

}  // namespace wpg
