/// @file
/// @brief Monte-Carlo estimate of the SNR of the WP update (paper eq. (5)) for any Sampler and
/// any cost, with a batch-means confidence interval, reproducible and multi-threaded.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/sampling/sampler.hpp>
#include <wpg/snr/analytic.hpp>

namespace wpg::snr {

/// Parameters of monte_carlo(). Every field has a default; `validate()` names the bad one.
template <int N = Dynamic>
struct MonteCarloParams {
  /// Number of updates dw = -(J(w0 + z) + v - b) z drawn in total.
  std::uint64_t samples = 100000;
  /// Seed of the wpg::Rng; batch k draws from the stream of Rng(seed) jumped k times.
  std::uint64_t seed = 1;
  /// Batches of the batch-means interval, and the unit of work handed to threads. The result
  /// depends on (seed, samples, batches), never on `threads`.
  Index batches = 64;
  /// Worker threads (std::jthread); 1 runs on the caller's thread.
  unsigned threads = 1;
  /// sigma_v, the standard deviation of the additive Gaussian noise v added to every J(w0 + z).
  double noise_std = 0.0;
  /// The baseline b. Default: J(w0) itself (no baseline error), evaluated once without noise.
  std::optional<double> baseline = std::nullopt;
  /// The true gradient of J at w0, which defines the parallel direction of eq. (6). Default:
  /// central differences of the (noise-free) cost with step `fd_step * max(1, |w0_i|)`.
  std::optional<Vector<N>> gradient = std::nullopt;
  /// Relative step of the finite-difference gradient.
  double fd_step = 1e-5;
  /// Half-width of the reported intervals in standard errors: 1.96 is about 95 %.
  double interval_z = 1.96;

  /// Throws InvalidArgument naming the first bad field. `dim` is the sampler's dimension.
  void validate(Index dim) const {
    constexpr const char* kWho = "snr::MonteCarloParams";
    if (batches < 2)
      detail::fail(kWho, "batches", ">= 2 (the interval needs at least two batch means)", batches);
    if (samples < 2 * static_cast<std::uint64_t>(batches))
      detail::fail(kWho, "samples", ">= 2 * batches = " + std::to_string(2 * batches), samples);
    if (threads < 1)
      detail::fail(kWho, "threads", ">= 1", threads);
    detail::require_non_negative(kWho, "noise_std", noise_std);
    if (baseline)
      detail::require_finite(kWho, "baseline", *baseline);
    if (gradient) {
      if (gradient->size() != dim)
        detail::fail(kWho, "gradient size", "the dimension " + std::to_string(dim),
                     gradient->size());
      detail::require_all_finite(kWho, "gradient", *gradient);
    }
    detail::require_positive(kWho, "fd_step", fd_step);
    detail::require_positive(kWho, "interval_z", interval_z);
  }
};

/// What monte_carlo() needs of a cost: `c(w)` returns something convertible to double for a
/// `const Vector<N>&`, and `C` is copyable (every batch calls its own copy).
template <class C, int N>
concept CostFunction = std::copy_constructible<C> && requires(C& c, const Vector<N>& w) {
  { c(w) } -> std::convertible_to<double>;
};

/// A Monte-Carlo estimate with its standard error and the interval value +- z * standard_error.
struct Estimate {
  double value = 0.0;
  double standard_error = 0.0;
  double low = 0.0;
  double high = 0.0;
};

/// What monte_carlo() measured.
struct MonteCarloResult {
  /// The SNR of paper eq. (5).
  Estimate snr;
  /// The alternative |E dw|^2 / E|dw - E dw|^2 (see snr_about_mean()); not eq. (5).
  Estimate snr_about_mean;
  /// Sample means of the update power per eta^2 (eta cancels in both SNRs).
  UpdatePower power;
  /// Number of samples drawn.
  std::uint64_t samples = 0;
};

}  // namespace wpg::snr

namespace wpg::detail {

/// Sums over one batch; `mean_sum` is the sum of the update vectors (J + v - b) z.
template <int N>
struct SnrBatch {
  double parallel = 0.0;
  double perpendicular = 0.0;
  Vector<N> mean_sum;
  std::uint64_t count = 0;
};

/// The two SNRs from pooled sums.
inline std::pair<double, double> snr_pair(double parallel, double perpendicular,
                                          double mean_norm_sq_sum, double count) {
  const snr::UpdatePower p{.parallel = parallel / count,
                           .perpendicular = perpendicular / count,
                           .mean_norm_sq = mean_norm_sq_sum / (count * count)};
  return {snr::snr(p), snr::snr_about_mean(p)};
}

}  // namespace wpg::detail

namespace wpg::snr {

/// Estimates the SNR of the update dw = -eta (J(w0 + z) + v - b) z at w0 (paper eqs. (5), (6),
/// (13)) from `params.samples` draws of `sampler`, v ~ N(0, noise_std^2).
///
/// The power along and across the true gradient are sample means, so eta cancels. The interval
/// is by batch means: the jackknife over the `batches` batch sums, which is valid for samplers
/// that correlate consecutive draws (Antithetic) as long as a batch is much longer than that
/// correlation. Every batch starts from a copy of `sampler` and of `cost` and from its own RNG
/// stream, so the result is bit-identical for any number of threads. `cost` is called as
/// `cost(w)` with a `const Vector<S::Dim>&`, concurrently on copies when threads > 1. Nothing is
/// allocated per sample.
///
/// Throws InvalidArgument for a sampler of dimension < 2, a w0 of the wrong size or not finite,
/// bad params, and a gradient (given or finite-difference) that is not finite or is zero.
template <Sampler S, CostFunction<S::Dim> Cost>
MonteCarloResult monte_carlo(const S& sampler, const Cost& cost, const Vector<S::Dim>& w0,
                             const MonteCarloParams<S::Dim>& params = {}) {
  static_assert(std::copy_constructible<S>, "monte_carlo copies the sampler for every batch");
  constexpr int Dim = S::Dim;
  constexpr const char* kWho = "snr::monte_carlo";
  const Index dim = sampler.dim();
  if (dim < 2)
    detail::fail(kWho, "sampler dim",
                 ">= 2 (the SNR needs a direction perpendicular to the gradient)", dim);
  if (w0.size() != dim)
    detail::fail(kWho, "w0 size", "the sampler's dimension " + std::to_string(dim), w0.size());
  detail::require_all_finite(kWho, "w0", w0);
  params.validate(dim);

  Cost center_cost = cost;
  Vector<Dim> gradient;
  if (params.gradient) {
    gradient = *params.gradient;
  } else {
    gradient.resize(dim);
    Vector<Dim> w = w0;
    for (Index i = 0; i < dim; ++i) {
      const double step = params.fd_step * std::max(1.0, std::abs(w0(i)));
      w(i) = w0(i) + step;
      const double up = static_cast<double>(center_cost(std::as_const(w)));
      w(i) = w0(i) - step;
      const double down = static_cast<double>(center_cost(std::as_const(w)));
      w(i) = w0(i);
      gradient(i) = (up - down) / (2.0 * step);
    }
    detail::require_all_finite(kWho, "finite-difference gradient", gradient);
  }
  const double gradient_norm = gradient.norm();
  if (!(gradient_norm > 0.0)) {
    detail::fail(kWho, params.gradient ? "gradient norm" : "finite-difference gradient norm",
                 "> 0 (the SNR of eq. (5) is undefined at a zero gradient)", gradient_norm);
  }
  const Vector<Dim> direction = gradient / gradient_norm;
  const double baseline = params.baseline ? *params.baseline : static_cast<double>(center_cost(w0));
  detail::require_finite(kWho, "baseline J(w0)", baseline);

  const auto batch_count = static_cast<std::size_t>(params.batches);
  std::vector<detail::SnrBatch<Dim>> batches(batch_count);
  std::vector<Rng> streams;
  streams.reserve(batch_count);
  Rng stream(params.seed);
  for (std::size_t k = 0; k < batch_count; ++k) {
    streams.push_back(stream);
    stream.jump();
    const std::uint64_t base = params.samples / batch_count;
    batches[k].count = base + (k < params.samples % batch_count ? 1 : 0);
    batches[k].mean_sum = Vector<Dim>::Zero(dim);
  }

  const double noise_std = params.noise_std;
  // One batch. Everything the loop touches is a local of this frame (copies of w0 and the
  // direction, a local sum) so the compiler can keep it in registers: the batch record is
  // written once at the end.
  auto run_batch = [&](std::size_t k) {
    S s = sampler;
    Cost c = cost;
    Rng rng = streams[k];
    const detail::NormalZiggurat& normal = detail::normal_ziggurat();
    const Vector<Dim> center = w0;
    const Vector<Dim> along_unit = direction;
    Vector<Dim> z(dim);
    Vector<Dim> w(dim);
    Vector<Dim> mean_sum = Vector<Dim>::Zero(dim);
    double parallel = 0.0;
    double perpendicular = 0.0;
    const std::uint64_t count = batches[k].count;
    for (std::uint64_t i = 0; i < count; ++i) {
      s.draw(rng, z);
      w.noalias() = center + z;
      double y = static_cast<double>(c(std::as_const(w))) - baseline;
      if (noise_std > 0.0)
        y += noise_std * detail::standard_normal(rng, normal);
      const double along = along_unit.dot(z);
      const double y2 = y * y;
      parallel += y2 * along * along;
      perpendicular += y2 * (z.squaredNorm() - along * along);
      mean_sum.noalias() += y * z;
    }
    batches[k].parallel = parallel;
    batches[k].perpendicular = perpendicular;
    batches[k].mean_sum = mean_sum;
  };

  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t k = next++; k < batch_count; k = next++) {
      try {
        run_batch(k);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error)
          error = std::current_exception();
        next = batch_count;
      }
    }
  };
  {
    const unsigned extra =
        std::min<unsigned>(params.threads, static_cast<unsigned>(batch_count)) - 1;
    std::vector<std::jthread> pool;
    pool.reserve(extra);
    for (unsigned t = 0; t < extra; ++t)
      pool.emplace_back(worker);
    worker();
  }  // joins
  if (error)
    std::rethrow_exception(error);

  // Pool in batch order (deterministic), then the jackknife over leave-one-batch-out estimates.
  double parallel = 0.0;
  double perpendicular = 0.0;
  Vector<Dim> mean_sum = Vector<Dim>::Zero(dim);
  double count = 0.0;
  for (const auto& b : batches) {
    parallel += b.parallel;
    perpendicular += b.perpendicular;
    mean_sum += b.mean_sum;
    count += static_cast<double>(b.count);
  }
  const auto [snr_value, about_mean_value] =
      detail::snr_pair(parallel, perpendicular, mean_sum.squaredNorm(), count);
  std::vector<std::pair<double, double>> leave_out(batch_count);
  std::pair<double, double> leave_out_mean{0.0, 0.0};
  for (std::size_t k = 0; k < batch_count; ++k) {
    const auto& b = batches[k];
    leave_out[k] = detail::snr_pair(parallel - b.parallel, perpendicular - b.perpendicular,
                                    (mean_sum - b.mean_sum).squaredNorm(),
                                    count - static_cast<double>(b.count));
    leave_out_mean.first += leave_out[k].first / static_cast<double>(batch_count);
    leave_out_mean.second += leave_out[k].second / static_cast<double>(batch_count);
  }
  double var_snr = 0.0;
  double var_about_mean = 0.0;
  for (const auto& [a, m] : leave_out) {
    var_snr += (a - leave_out_mean.first) * (a - leave_out_mean.first);
    var_about_mean += (m - leave_out_mean.second) * (m - leave_out_mean.second);
  }
  const double jack = static_cast<double>(batch_count - 1) / static_cast<double>(batch_count);
  auto estimate = [&](double value, double variance) {
    const double se = std::sqrt(jack * variance);
    return Estimate{.value = value,
                    .standard_error = se,
                    .low = value - params.interval_z * se,
                    .high = value + params.interval_z * se};
  };
  return {.snr = estimate(snr_value, var_snr),
          .snr_about_mean = estimate(about_mean_value, var_about_mean),
          .power = {.parallel = parallel / count,
                    .perpendicular = perpendicular / count,
                    .mean_norm_sq = mean_sum.squaredNorm() / (count * count)},
          .samples = params.samples};
}

}  // namespace wpg::snr
