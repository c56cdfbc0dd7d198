/// @file
/// @brief The paper's final learning configuration for the stroke, as one documented preset that
/// wpg-learn, the tests and the benchmarks share.
#pragma once

#include <cmath>

#include <wpg/baseline/baseline.hpp>
#include <wpg/core/error.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/policy/symmetric_stroke.hpp>
#include <wpg/sampling/shell_sampler.hpp>

namespace wpg {

/// How the stroke is learned (paper secs. 6.3-6.4): shell sampling, one-flap trials, a
/// moving-average baseline, and w kept at its initial norm (the stroke is blind to |w|; see
/// SymmetricStroke). These are wpg-learn's defaults.
///
/// The paper's rig used a radius of about 4 % of |w|. On MockPlate, whose one-flap rewards have
/// a coefficient of variation of 0.11, the SNR-optimal radius is larger (paper sec. 5.3: more
/// noise, larger optimal magnitude): over 20 seeds of 400 online trials, at 4 % at most 10 of
/// 20 runs end at >= 95 % of the optimum (eta = 0.15, 0.3, 0.5), at 10 % and eta = 0.15 all 20
/// do (docs/learning.md, "The radius").
struct StrokeLearningParams {
  /// Shell radius as a fraction of |w|; a Gaussian of the same RMS magnitude has
  /// sigma = radius_fraction |w| / sqrt(5).
  double radius_fraction = 0.10;
  /// eta in dw = eta (J - b) z, for rewards of order 1-10 (the inverse cost of transport).
  double learning_rate = 0.15;
  /// gamma of the moving-average baseline.
  double baseline_gamma = 0.2;

  void validate() const {
    detail::require_positive("StrokeLearningParams", "radius_fraction", radius_fraction);
    detail::require_positive("StrokeLearningParams", "learning_rate", learning_rate);
    detail::require_in_half_open("StrokeLearningParams", "baseline_gamma", baseline_gamma, 0.0,
                                 1.0);
  }

  /// The WP settings for maximising the reward from w0. Throws InvalidArgument naming the field
  /// for bad settings, or for a w0 that is not finite or is zero.
  WeightPerturbationParams<5> update(const SymmetricStroke::Parameters& w0) const {
    validate();
    detail::require_all_finite("StrokeLearningParams", "w0", w0);
    if (!(w0.norm() > 0.0))
      detail::fail("StrokeLearningParams", "w0", "non-zero (only its direction is a stroke)", 0.0);
    return {.learning_rate = learning_rate, .goal = Goal::maximize, .fixed_norm = w0.norm()};
  }

  /// The shell-sampling optimiser of the paper's final configuration, starting at w0.
  ShellWeightPerturbation<5> shell_optimizer(const SymmetricStroke::Parameters& w0) const {
    const WeightPerturbationParams<5> settings = update(w0);  // checks before the sampler does
    return {w0, ShellSampler<5>(radius_fraction * w0.norm()), settings,
            MovingAverageBaseline(baseline_gamma)};
  }

  /// The same with Gaussian sampling of matched RMS magnitude (the comparison of paper Fig. 5).
  GaussianWeightPerturbation<5> gaussian_optimizer(const SymmetricStroke::Parameters& w0) const {
    const WeightPerturbationParams<5> settings = update(w0);
    return {w0, GaussianSampler<5>(radius_fraction * w0.norm() / std::sqrt(5.0)), settings,
            MovingAverageBaseline(baseline_gamma)};
  }
};

}  // namespace wpg
