/// @file
/// @brief The paper's final learning configuration for the stroke, as one documented preset that
/// wpg-learn, the tests and the benchmarks share.
#pragma once

#include <cmath>
#include <utility>

#include <wpg/baseline/baseline.hpp>
#include <wpg/core/error.hpp>
#include <wpg/learning/snr_tuned.hpp>
#include <wpg/learning/weight_perturbation.hpp>
#include <wpg/policy/symmetric_stroke.hpp>
#include <wpg/sampling/gaussian_sampler.hpp>
#include <wpg/sampling/sampler.hpp>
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
  /// Shell radius as a fraction of |w|.
  double radius_fraction = 0.10;
  /// Gaussian sigma per component as a fraction of |w|; 0: radius_fraction / sqrt(5), the same
  /// RMS magnitude as the shell.
  double sigma_fraction = 0.0;
  /// eta in dw = eta (J - b) z, for rewards of order 1-10 (the inverse cost of transport).
  double learning_rate = 0.15;
  /// gamma of the moving-average baseline.
  double baseline_gamma = 0.2;
  /// Decay of the eligibility trace (WeightPerturbationParams::trace_decay); 0: none.
  double trace_decay = 0.0;
  /// eta in dw = eta (J - b) / rms(J - b) z, the step with the reward normalised
  /// (SnrTunedParams::normalize_reward): the step in units of the radius, whatever the reward's
  /// scale.
  double normalized_learning_rate = 0.1;

  void validate() const {
    constexpr const char* kWho = "StrokeLearningParams";
    detail::require_positive(kWho, "radius_fraction", radius_fraction);
    detail::require_non_negative(kWho, "sigma_fraction", sigma_fraction);
    detail::require_positive(kWho, "learning_rate", learning_rate);
    detail::require_in_half_open(kWho, "baseline_gamma", baseline_gamma, 0.0, 1.0);
    if (!(trace_decay >= 0.0 && trace_decay < 1.0))
      detail::fail(kWho, "trace_decay", "in [0, 1)", trace_decay);
    detail::require_positive(kWho, "normalized_learning_rate", normalized_learning_rate);
  }

  /// The WP settings for maximising the reward from w0 (of any scale-invariant stroke policy:
  /// SymmetricStroke, FourierStroke, BaseWaveformStroke). Throws InvalidArgument naming the field
  /// for bad settings, or for a w0 that is not finite or is zero.
  template <int N>
  WeightPerturbationParams<N> update(const Vector<N>& w0) const {
    validate();
    detail::require_all_finite("StrokeLearningParams", "w0", w0);
    if (!(detail::safe_norm(w0) > 0.0))
      detail::fail("StrokeLearningParams", "w0", "non-zero (only its direction is a stroke)", 0.0);
    return {.learning_rate = learning_rate,
            .goal = Goal::maximize,
            .fixed_norm = detail::safe_norm(w0),
            .trace_decay = trace_decay};
  }

  /// The shell of radius radius_fraction |w0|.
  template <int N>
  ShellSampler<N> shell_sampler(const Vector<N>& w0) const {
    (void)update(w0);  // names a bad setting before the sampler does
    return ShellSampler<N>(w0.size(), radius_fraction * detail::safe_norm(w0));
  }

  /// The Gaussian of sigma sigma_fraction |w0| (by default of the shell's RMS magnitude,
  /// radius_fraction / sqrt(dimension)).
  template <int N>
  GaussianSampler<N> gaussian_sampler(const Vector<N>& w0) const {
    (void)update(w0);
    const double fraction = sigma_fraction > 0.0
                                ? sigma_fraction
                                : radius_fraction / std::sqrt(static_cast<double>(w0.size()));
    return GaussianSampler<N>(w0.size(), fraction * detail::safe_norm(w0));
  }

  /// WP from w0 with these settings, any sampler and any baseline.
  template <Sampler S, Baseline B>
  WeightPerturbation<S, B> optimizer(const Vector<S::Dim>& w0, S sampler, B baseline) const {
    return {w0, std::move(sampler), update(w0), std::move(baseline)};
  }

  /// Shell WP from w0 whose radius (from radius_fraction |w0|) is tuned online and whose step is
  /// normalised as `tuned` says, with the moving-average baseline; eta is
  /// normalized_learning_rate when the reward is normalised, learning_rate otherwise.
  SnrTunedWeightPerturbation<5> snr_tuned_optimizer(const SymmetricStroke::Parameters& w0,
                                                    SnrTunedParams tuned) const {
    WeightPerturbationParams<5> wp = update(w0);
    if (tuned.normalize_reward)
      wp.learning_rate = normalized_learning_rate;
    return SnrTunedWeightPerturbation<5>(
        {w0, shell_sampler(w0), wp, MovingAverageBaseline(baseline_gamma)}, tuned);
  }

  /// The shell-sampling optimiser of the paper's final configuration, starting at w0.
  ShellWeightPerturbation<5> shell_optimizer(const SymmetricStroke::Parameters& w0) const {
    return optimizer(w0, shell_sampler(w0), MovingAverageBaseline(baseline_gamma));
  }

  /// The same with Gaussian sampling (the comparison of paper Fig. 5).
  GaussianWeightPerturbation<5> gaussian_optimizer(const SymmetricStroke::Parameters& w0) const {
    return optimizer(w0, gaussian_sampler(w0), MovingAverageBaseline(baseline_gamma));
  }
};

}  // namespace wpg
