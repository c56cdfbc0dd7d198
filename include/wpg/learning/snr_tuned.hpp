/// @file
/// @brief Shell weight perturbation whose radius is tuned online from the trials themselves
/// towards the SNR-optimal one of paper sec. 5.4 (snr::optimal_shell), shrunk as the gradient
/// vanishes, whose step is normalised by a running estimate of the reward's scale, and whose
/// step length adapts to the consistency of successive updates. Derivation and biases:
/// docs/learning.md, "The SNR-tuned radius".
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <utility>

#include <wpg/baseline/baseline.hpp>
#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>
#include <wpg/detail/text_io.hpp>
#include <wpg/learning/optimizer.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/sampling/shell_sampler.hpp>

namespace wpg {

/// Parameters of SnrTunedWeightPerturbation. Every field has a default; `validate()` names the
/// bad one.
struct SnrTunedParams {
  /// Tune the radius (true) or keep the initial one (false: only the reward normalisation).
  bool tune_radius = true;
  /// Divide the step by the running RMS of J - b, so that dw = eta (J - b) / rms(J - b) z does
  /// not change when the reward is multiplied by a constant.
  bool normalize_reward = true;
  /// Effective number of trials of the exponentially weighted estimators (the window). 60 with
  /// the step adaptation: with 40, MockPlate's measured reward over the last 50 trials was lower
  /// (docs/learning.md).
  double window = 60.0;
  /// The radius alternates between r (1 + dither) and r (1 - dither) in the pattern + - - +
  /// (which cancels a linear drift of J over each four trials), so that the curvature along the
  /// sampled directions shows in the difference of their rewards.
  double dither = 0.25;
  /// Per update, log r moves by `gain` times log(target / r), at most `max_change`.
  double gain = 0.2;
  double max_change = 0.05;
  /// The gradient's radius is this many times |g| / kappa. Above 1 it is a margin for the
  /// estimators' noise: where |g| / kappa and r_snr are about equal, the smaller of the two noisy
  /// estimates lies below both (with 1 the radius settled 11-16 % below snr::optimal_shell() on
  /// the Fig. 4 bowl at sigma_v^2 = 0.65, with 1.2 within 6 %, both with the window of 40;
  /// docs/snr.md), and the window's mean gradient underestimates |g| while w moves. It costs
  /// exploration near the optimum: on MockPlate 2 made the measured reward worse, 1.2 changed it by
  /// less than the seeds' spread.
  double gradient_factor = 1.2;
  /// The curvature counts only where it is this many standard errors above 0; below, the radius
  /// grows (without curvature the SNR grows with the radius, snr::optimal_shell()). 0: any
  /// positive estimate counts (on MockPlate 2 kept the radius too large near the optimum).
  double curvature_significance = 0.0;
  /// The target radius never falls below this fraction of the SNR-optimal radius, so that the
  /// learner keeps exploring at the optimum (where the estimated gradient is noise).
  double min_snr_fraction = 0.25;
  /// Absolute bounds on the radius r.
  double min_radius = 1e-6;
  double max_radius = 1e6;
  /// Adapt the step length eta from the consistency of successive updates (cumulative step-size
  /// adaptation, docs/learning.md): eta grows while the updates agree and shrinks while they
  /// cancel, independently of the radius.
  bool adapt_step = true;
  /// The rate c of the smoothed path of the updates (its window is about 1 / c trials).
  double step_path = 0.1;
  /// Per update, log eta moves by c / (2 step_damping) (|p|^2 / E|p|^2 - 1).
  double step_damping = 1.0;
  /// eta stays within [min_step_factor, max_step_factor] times its initial value.
  double min_step_factor = 0.1;
  double max_step_factor = 3.0;

  void validate() const {
    constexpr const char* kWho = "SnrTunedParams";
    if (!(window >= 4.0) || !std::isfinite(window))
      detail::fail(kWho, "window", "finite and >= 4", window);
    detail::require_in_closed(kWho, "dither", dither, 0.0, 0.9);
    if (tune_radius && !(dither > 0.0))
      detail::fail(kWho, "dither", "> 0 when tune_radius (it measures the curvature)", dither);
    detail::require_in_closed(kWho, "gain", gain, 0.0, 1.0);
    detail::require_positive(kWho, "max_change", max_change);
    detail::require_positive(kWho, "gradient_factor", gradient_factor);
    detail::require_non_negative(kWho, "curvature_significance", curvature_significance);
    detail::require_in_closed(kWho, "min_snr_fraction", min_snr_fraction, 0.0, 1.0);
    detail::require_positive(kWho, "min_radius", min_radius);
    detail::require_positive(kWho, "max_radius", max_radius);
    if (!(min_radius < max_radius))
      detail::fail(kWho, "min_radius", "< max_radius = " + detail::to_text(max_radius), min_radius);
    detail::require_in_closed(kWho, "step_path", step_path, 1e-3, 1.0);
    detail::require_positive(kWho, "step_damping", step_damping);
    detail::require_in_closed(kWho, "min_step_factor", min_step_factor, 1e-6, 1.0);
    detail::require_in_closed(kWho, "max_step_factor", max_step_factor, 1.0, 1e6);
  }
};

/// What the estimators of SnrTunedWeightPerturbation say about the last trials (all in the
/// reward's units; NaN before there are values enough).
struct SnrEstimate {
  /// sqrt(E[(J - b)^2]), the scale the step is normalised by.
  double reward_scale = 0.0;
  /// kappa = -h (for a reward; h for a cost): the curvature towards worse values along the
  /// sampled directions, tr(H) / N of the local quadratic model.
  double curvature = 0.0;
  /// The standard error of `curvature`.
  double curvature_error = 0.0;
  /// |g|^2, the squared gradient, from two independent halves of the trials (unbiased by noise).
  double gradient_norm_sq = 0.0;
  /// s^2 = e^2 + sigma_v^2: what J - b holds besides the gradient's and the dither's parts.
  double noise_variance = 0.0;
  /// sqrt(2 s / kappa): snr::optimal_shell() of the local model (infinity without curvature).
  double snr_radius = 0.0;
  /// gradient_factor |g| / kappa: with the factor 1, the radius whose exploration loss
  /// kappa r^2 / 2 equals the policy's own gap |g|^2 / (2 kappa) to the model's optimum.
  double gradient_radius = 0.0;
};

/// Shell weight perturbation (WeightPerturbation with a ShellSampler) that tunes its radius online
/// (paper secs. 5.3-5.4: the SNR-optimal magnitude moves with the noise and the curvature):
///
///     r_target = max(min_snr_fraction r_snr, min(r_snr, r_grad)),
///     r_snr = sqrt(2 s / kappa),  r_grad = gradient_factor |g| / kappa,
///
/// from exponentially weighted estimates over the last `window` trials of the noise s^2, the
/// curvature kappa along the sampled directions (from the dithered radius) and the gradient
/// |g|^2 (SnrEstimate). With gradient_factor 1, r_grad < r_snr exactly where |g|^2 < 2 kappa s,
/// where sec. 5.3's phi at r_snr exceeds (N + 2) / 2: where the gradient is larger, the target is
/// snr::optimal_shell()'s radius of the local model, with the moving-average baseline's own error
/// in s (docs/snr.md, "The tuned radius on the Fig. 4 bowl": the defaults settle within 5 % of it
/// there). With `normalize_reward`, the step is eta (J - b) / rms(J - b) z. With `adapt_step`,
/// eta itself follows the consistency of successive updates (cumulative step-size adaptation):
///
///     p <- (1 - c) p + sqrt(c (2 - c)) u,  q <- (1 - c)^2 q + c (2 - c) |u|^2,
///     log eta <- log eta + c / (2 step_damping) (|p|^2 / q - 1),
///
/// u = (J - b) z / r_i, c = step_path: q is E|p|^2 for uncorrelated updates, so eta grows while
/// the updates agree (the approach) and shrinks while they cancel (the walk about an optimum),
/// within [min_step_factor, max_step_factor] of its initial value. The estimators' state (the
/// path's included) is part of save()/load(). It asks and tells as WeightPerturbation does.
template <int N = Dynamic, Baseline B = MovingAverageBaseline>
class SnrTunedWeightPerturbation {
 public:
  static_assert(!B::evaluates_center, "the estimators take one perturbed value per update");
  using Inner = WeightPerturbation<ShellSampler<N>, B>;
  using VectorType = typename Inner::VectorType;

  /// `inner`: the optimiser at its initial radius and learning rate (eta; with normalize_reward
  /// the step is eta (J - b) / rms(J - b) z). Throws InvalidArgument for bad `params`.
  explicit SnrTunedWeightPerturbation(Inner inner, SnrTunedParams params = {})
      : m_inner(std::move(inner)),
        m_params(params),
        m_eta(m_inner.params().learning_rate),
        m_radius(m_inner.sampler().radius()),
        m_trial_radius(m_radius) {
    m_params.validate();
    if (!(m_radius >= m_params.min_radius && m_radius <= m_params.max_radius)) {
      detail::fail("SnrTunedWeightPerturbation", "initial radius",
                   "within [min_radius, max_radius]", m_radius);
    }
    m_g_even.setZero(m_inner.parameters().size());
    m_g_odd.setZero(m_inner.parameters().size());
    m_path.setZero(m_inner.parameters().size());
  }

  template <std::uniform_random_bit_generator G>
  const VectorType& ask(G& rng) {
    if (m_inner.pending() == Inner::Pending::none) {
      m_trial_radius =
          m_params.tune_radius ? m_radius * (1.0 + m_params.dither * dither_sign()) : m_radius;
      m_inner.set_sampler(ShellSampler<N>(m_inner.parameters().size(), m_trial_radius));
    }
    return m_inner.ask(rng);
  }

  /// WeightPerturbation::try_tell(), then the estimators and the radius take the trial in.
  [[nodiscard]] bool try_tell(double value) {
    if (!std::isfinite(value))
      return false;
    const bool has_baseline = m_inner.baseline().value().has_value();
    const double b = m_inner.baseline().value().value_or(value);
    const double d = value - b;
    const double eta = learning_rate();
    if (m_params.normalize_reward) {
      // The scale including this trial: the first step is then eta sign(J - b) z.
      const double w = decay() * m_weight + 1.0;
      const double mean_d2 = (decay() * m_sum_d2 + d * d) / w;
      m_inner.set_learning_rate(mean_d2 > 0.0 ? eta / std::sqrt(mean_d2) : eta);
    } else if (m_params.adapt_step) {
      m_inner.set_learning_rate(eta);
    }
    const VectorType z = m_inner.perturbation();
    if (!m_inner.try_tell(value))
      return false;
    if (has_baseline)
      observe(d, z);
    return true;
  }

  void discard() noexcept { m_inner.discard(); }
  const VectorType& parameters() const noexcept { return m_inner.parameters(); }
  double last_baseline() const noexcept { return m_inner.last_baseline(); }
  /// The radius r the next trials are dithered about.
  double radius() const noexcept { return m_radius; }
  /// The radius of the pending or last trial, r (1 +- dither).
  double trial_radius() const noexcept { return m_trial_radius; }
  /// eta for the next update (before the reward normalisation): the initial one times the step
  /// adaptation's factor.
  double learning_rate() const noexcept { return m_eta * m_step_factor; }
  const Inner& inner() const noexcept { return m_inner; }
  const SnrTunedParams& params() const noexcept { return m_params; }

  /// The estimators' current values.
  SnrEstimate estimate() const {
    SnrEstimate e;
    const double nan = std::nan("");
    const double n = static_cast<double>(m_inner.parameters().size());
    const double r2 = m_radius * m_radius;
    e.reward_scale = m_weight > 0.0 ? std::sqrt(m_sum_d2 / m_weight) : nan;
    e.curvature =
        std::abs(m_sum_sign_r2) > 0.0 ? 2.0 * goal_sign() * m_sum_sign_d / m_sum_sign_r2 : nan;
    // The weighted mean of sign (J - b) has the variance E[(J - b)^2] / n_eff, with the
    // effective count n_eff = (sum of weights)^2 / (sum of squared weights).
    e.curvature_error =
        m_weight_sq > 0.0
            ? 2.0 * std::sqrt(m_sum_d2 / m_weight / (m_weight * m_weight / m_weight_sq)) /
                  std::abs(m_sum_sign_r2 / m_weight)
            : nan;
    e.gradient_norm_sq = m_weight_even > 0.0 && m_weight_odd > 0.0
                             ? (m_g_even / m_weight_even).dot(m_g_odd / m_weight_odd)
                             : nan;
    const double dither_power =
        0.25 * e.curvature * e.curvature * std::pow(2.0 * m_params.dither * r2, 2);
    e.noise_variance = e.reward_scale * e.reward_scale -
                       std::max(0.0, e.gradient_norm_sq) * r2 / n -
                       (m_params.tune_radius ? dither_power : 0.0);
    e.noise_variance = std::max(e.noise_variance, 0.0);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const bool curved = e.curvature > m_params.curvature_significance * e.curvature_error;
    e.snr_radius = curved ? std::sqrt(2.0 * std::sqrt(e.noise_variance) / e.curvature) : kInf;
    e.gradient_radius = curved ? m_params.gradient_factor *
                                     std::sqrt(std::max(0.0, e.gradient_norm_sq)) / e.curvature
                               : kInf;
    return e;
  }

  void save(std::ostream& os) const {
    m_inner.save(os);
    os << "wpg.snr_tuned 2\n";
    detail::write_scalar(os, "radius", m_radius);
    detail::write_scalar(os, "trial_radius", m_trial_radius);
    detail::write_count(os, "told", m_told);
    detail::write_scalar(os, "weight", m_weight);
    detail::write_scalar(os, "weight_sq", m_weight_sq);
    detail::write_scalar(os, "sum_d2", m_sum_d2);
    detail::write_scalar(os, "sum_sign_d", m_sum_sign_d);
    detail::write_scalar(os, "sum_sign_r2", m_sum_sign_r2);
    detail::write_scalar(os, "weight_even", m_weight_even);
    detail::write_scalar(os, "weight_odd", m_weight_odd);
    detail::write_vector(os, "g_even", m_g_even);
    detail::write_vector(os, "g_odd", m_g_odd);
    detail::write_scalar(os, "step_factor", m_step_factor);
    detail::write_scalar(os, "path_expected", m_path_expected);
    detail::write_vector(os, "path", m_path);
  }

  /// Restores a state written by save() into an object built with the same parameters. Throws
  /// FormatError on corrupt or mismatched text; the object is then unchanged.
  void load(std::istream& is) {
    SnrTunedWeightPerturbation next = *this;
    next.m_inner.load(is);
    if (detail::read_count_field(is, "wpg.snr_tuned") != 2)
      throw FormatError("state: unsupported wpg.snr_tuned version");
    next.m_radius = detail::read_scalar(is, "radius");
    next.m_trial_radius = detail::read_scalar(is, "trial_radius");
    next.m_told = detail::read_count_field(is, "told");
    next.m_weight = detail::read_scalar(is, "weight");
    next.m_weight_sq = detail::read_scalar(is, "weight_sq");
    next.m_sum_d2 = detail::read_scalar(is, "sum_d2");
    next.m_sum_sign_d = detail::read_scalar(is, "sum_sign_d");
    next.m_sum_sign_r2 = detail::read_scalar(is, "sum_sign_r2");
    next.m_weight_even = detail::read_scalar(is, "weight_even");
    next.m_weight_odd = detail::read_scalar(is, "weight_odd");
    detail::read_vector(is, "g_even", next.m_g_even);
    detail::read_vector(is, "g_odd", next.m_g_odd);
    next.m_step_factor = detail::read_scalar(is, "step_factor");
    next.m_path_expected = detail::read_scalar(is, "path_expected");
    detail::read_vector(is, "path", next.m_path);
    const double values[] = {next.m_trial_radius, next.m_weight,     next.m_weight_sq,
                             next.m_sum_d2,       next.m_sum_sign_d, next.m_sum_sign_r2,
                             next.m_weight_even,  next.m_weight_odd, next.m_step_factor,
                             next.m_path_expected};
    const bool finite = std::all_of(std::begin(values), std::end(values),
                                    [](double v) { return std::isfinite(v); });
    if (!finite ||
        !(next.m_radius >= m_params.min_radius && next.m_radius <= m_params.max_radius) ||
        !(next.m_trial_radius > 0.0) || next.m_weight < 0.0 || next.m_sum_d2 < 0.0 ||
        !(next.m_step_factor >= m_params.min_step_factor &&
          next.m_step_factor <= m_params.max_step_factor) ||
        next.m_path_expected < 0.0 || next.m_path.size() != m_path.size() ||
        !next.m_path.allFinite() || next.m_g_even.size() != m_g_even.size() ||
        next.m_g_odd.size() != m_g_odd.size() || !next.m_g_even.allFinite() ||
        !next.m_g_odd.allFinite()) {
      throw FormatError("state: wpg.snr_tuned holds values that do not fit this object");
    }
    *this = std::move(next);
  }

 private:
  double decay() const noexcept { return 1.0 - 1.0 / m_params.window; }
  /// +1 for a cost (a worse value is larger), -1 for a reward.
  double goal_sign() const noexcept { return m_inner.params().goal == Goal::minimize ? 1.0 : -1.0; }
  /// + - - + over the updates told so far.
  double dither_sign() const noexcept {
    const std::uint64_t k = m_told % 4;
    return k == 0 || k == 3 ? 1.0 : -1.0;
  }

  /// One update's d = J - b with its perturbation z: the estimators, then the radius.
  void observe(double d, const VectorType& z) {
    const double lambda = decay();
    const double r2 = m_trial_radius * m_trial_radius;
    const double n = static_cast<double>(z.size());
    const double sign = m_params.tune_radius ? dither_sign() : 0.0;
    m_weight = lambda * m_weight + 1.0;
    m_weight_sq = lambda * lambda * m_weight_sq + 1.0;
    m_sum_d2 = lambda * m_sum_d2 + d * d;
    m_sum_sign_d = lambda * m_sum_sign_d + sign * d;
    m_sum_sign_r2 = lambda * m_sum_sign_r2 + sign * r2;
    // E[(J - b) z] = (r^2 / N) g for the shell (E[z z^T] = r^2 / N I); two halves for |g|^2.
    const double goal = -goal_sign();  // g as the direction of improvement
    if (m_told % 2 == 0) {
      m_weight_even = lambda * m_weight_even + 1.0;
      m_g_even = lambda * m_g_even + (goal * n * d / r2) * z;
    } else {
      m_weight_odd = lambda * m_weight_odd + 1.0;
      m_g_odd = lambda * m_g_odd + (goal * n * d / r2) * z;
    }
    ++m_told;
    if (m_params.adapt_step)
      adapt_step(goal * d / m_trial_radius, z);
    if (!m_params.tune_radius || m_weight < 4.0)
      return;
    const SnrEstimate e = estimate();
    double target = m_radius * std::exp(m_params.max_change / m_params.gain);  // grow
    if (std::isfinite(e.snr_radius)) {
      target = std::max(m_params.min_snr_fraction * e.snr_radius,
                        std::min(e.snr_radius, e.gradient_radius));
    }
    const double step = std::clamp(m_params.gain * std::log(target / m_radius),
                                   -m_params.max_change, m_params.max_change);
    if (std::isfinite(step))
      m_radius = std::clamp(m_radius * std::exp(step), m_params.min_radius, m_params.max_radius);
  }

  /// Cumulative step-size adaptation on the update directions u = (J - b) z / r_i (signed as
  /// improvements): the path p = (1 - c) p + sqrt(c (2 - c)) u and the length it would have if
  /// the u were uncorrelated, E|p|^2 = (1 - c)^2 E|p|^2 + c (2 - c) |u|^2; eta grows where
  /// |p|^2 is longer, shrinks where it is shorter.
  void adapt_step(double scale, const VectorType& z) {
    const double c = m_params.step_path;
    const double keep = 1.0 - c;
    m_path = keep * m_path + (std::sqrt(c * (2.0 - c)) * scale) * z;
    m_path_expected =
        keep * keep * m_path_expected + c * (2.0 - c) * scale * scale * z.squaredNorm();
    if (!(m_path_expected > 0.0))
      return;
    const double change =
        c / (2.0 * m_params.step_damping) * (m_path.squaredNorm() / m_path_expected - 1.0);
    m_step_factor = std::clamp(m_step_factor * std::exp(change), m_params.min_step_factor,
                               m_params.max_step_factor);
  }

  Inner m_inner;
  SnrTunedParams m_params;
  double m_eta;
  double m_radius;
  double m_trial_radius;
  std::uint64_t m_told = 0;
  double m_weight = 0.0;
  double m_weight_sq = 0.0;
  double m_sum_d2 = 0.0;
  double m_sum_sign_d = 0.0;
  double m_sum_sign_r2 = 0.0;
  double m_weight_even = 0.0;
  double m_weight_odd = 0.0;
  VectorType m_g_even;
  VectorType m_g_odd;
  double m_step_factor = 1.0;
  double m_path_expected = 0.0;
  VectorType m_path;
};

static_assert(AskTellOptimizer<SnrTunedWeightPerturbation<5>>);

}  // namespace wpg
