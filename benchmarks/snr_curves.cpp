// wpg-snr-curves: the SNR of the WP update (paper eq. (5)) against the sampling magnitude, by
// Monte-Carlo with a 95 % interval and, where one applies, the closed form (docs/snr.md).
// The defaults reproduce paper Fig. 4: N = 2, Hessian 2 I, noise variances 0 ... 0.65, at the
// point w0 = (1, 0) (|grad J| = 2; the paper does not give its point), for shell AND Gaussian.
//
//   wpg-snr-curves --exact-noise --common-random-numbers --csv docs/figures/snr_vs_magnitude.csv
//
// Every number is written in shortest round-trip form (the closed-form column is the double
// wpg::snr computes, to the last bit); `samples` is the count per point, which --precision grows.
// A bad flag or value is exit code 2, an unwritable CSV 1 (wpg_tool.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "progress.hpp"
#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

using VectorX = wpg::Vector<wpg::Dynamic>;

/// `v` in shortest round-trip form: every digit a double has, none more.
std::string text(double v) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, end);
}

// J(w) = (1/2) sum_i H_ii w_i^2: a bowl with its minimum at the origin and a diagonal Hessian.
struct DiagonalBowl {
  VectorX hessian;
  double operator()(const VectorX& w) const { return 0.5 * w.cwiseProduct(w).dot(hessian); }
};

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{
      "wpg-snr-curves: the SNR of the WP update against the sampling magnitude (paper Fig. 4), as "
      "CSV"};
  app.describe("wpg-snr-curves",
               {"wpg-snr-curves --exact-noise --common-random-numbers --csv "
                "docs/figures/snr_vs_magnitude.csv",
                "wpg-snr-curves --dim 5 --noise-vars 0.3 --steps 4 --exact-noise --precision 0.01",
                "wpg-snr-curves --samplers shell --noise-vars 0,0.26 --samples 20000",
                "wpg-snr-curves --dim 5 --hessian 2,2,2,2,8 --point 1,1,0,0,0 --csv out.csv"});
  std::vector<std::string> samplers{"shell", "gaussian"};
  int dim = 2;
  std::vector<double> noise_vars{0.0, 0.13, 0.26, 0.39, 0.52, 0.65};
  std::vector<double> hessian{2.0};
  std::vector<double> point;  // empty: (1, 0, ..., 0)
  double baseline_error = 0.0;
  double magnitude_min = 0.05;
  double magnitude_max = 2.5;
  int steps = 50;
  std::uint64_t samples = 200000;
  std::uint64_t seed = 1;
  unsigned threads = 2;
  double precision = 0.0;
  std::uint64_t max_samples = 100000000;
  bool exact_noise = false;
  bool control_variates = false;
  bool common = false;
  std::string kernel = "automatic";
  std::string csv;
  app.add_option("--samplers", samplers, "Distributions to sweep: shell, gaussian")
      ->delimiter(',')
      ->check(wpg_tool::one_of({"shell", "gaussian"}))
      ->capture_default_str();
  app.add_option("--dim", dim, "Number of parameters N (>= 2)")
      ->check(wpg_tool::whole(2, 1000))
      ->capture_default_str();
  app.add_option("--noise-vars", noise_vars, "Variances sigma_v^2 of the additive noise")
      ->delimiter(',')
      ->check(wpg_tool::non_negative())
      ->capture_default_str();
  app.add_option("--hessian", hessian,
                 "Diagonal of the Hessian: one value h for h I, or N values (no closed form "
                 "unless all equal)")
      ->delimiter(',')
      ->check(wpg_tool::finite())
      ->capture_default_str();
  app.add_option("--point", point, "w0, N values (the bowl's minimum is the origin)")
      ->delimiter(',')
      ->check(wpg_tool::finite())
      ->default_str("1,0,...,0");
  app.add_option("--baseline-error", baseline_error, "e = J(w0) - b, the baseline's error")
      ->check(wpg_tool::finite())
      ->capture_default_str();
  app.add_option("--magnitude-min", magnitude_min, "Smallest RMS magnitude sqrt(E|z|^2)")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--magnitude-max", magnitude_max, "Largest RMS magnitude")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--steps", steps, "Magnitudes, log-spaced from min to max")
      ->check(wpg_tool::whole(1, 100000))
      ->capture_default_str();
  app.add_option("--samples", samples, "Monte-Carlo samples per point")
      ->check(wpg_tool::whole<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--precision", precision,
                 "Stop each point at this relative 95 % half-width (0: --samples only): reruns "
                 "it with more samples until met; with --common-random-numbers the whole grid, "
                 "until its widest point meets it")
      ->check(wpg_tool::non_negative())
      ->capture_default_str();
  app.add_option("--max-samples", max_samples, "Cap of --precision, samples per point")
      ->check(wpg_tool::whole<std::uint64_t>(1))
      ->capture_default_str();
  app.add_flag("--exact-noise", exact_noise,
               "Integrate the synthetic noise exactly instead of drawing it (docs/snr.md)");
  app.add_flag("--control-variates", control_variates,
               "Control variates from the sampler's moments (docs/snr.md)");
  app.add_flag("--common-random-numbers", common,
               "One pass per sampler over the whole magnitude x noise grid, the same draws for "
               "every point: each point calibrated, their errors correlated (docs/snr.md)");
  app.add_option("--kernel", kernel,
                 "The estimator's kernel: automatic (avx512 where the CPU has it), portable (the "
                 "same numbers on every CPU) or avx512 (docs/snr.md, \"Kernels\")")
      ->check(wpg_tool::one_of({"automatic", "portable", "avx512"}))
      ->capture_default_str();
  app.add_option("--seed", seed,
                 "Seed of the wpg::Rng (each point: seed + its index; with "
                 "--common-random-numbers each sampler: seed + its index)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--threads", threads, "Worker threads of the estimator")
      ->check(wpg_tool::whole(1u, 256u))
      ->capture_default_str();
  app.add_option("--csv", csv, "Output CSV file")->check(wpg_tool::path())->default_str("stdout");
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }

  try {
    const auto n = static_cast<wpg::Index>(dim);
    if (hessian.size() == 1)
      hessian.assign(static_cast<std::size_t>(dim), hessian.front());
    if (static_cast<wpg::Index>(hessian.size()) != n)
      throw wpg::InvalidArgument("--hessian: give 1 or N = " + std::to_string(dim) + " values");
    if (point.empty()) {
      point.assign(static_cast<std::size_t>(dim), 0.0);
      point.front() = 1.0;
    }
    if (static_cast<wpg::Index>(point.size()) != n)
      throw wpg::InvalidArgument("--point: give N = " + std::to_string(dim) + " values");
    if (!(magnitude_max >= magnitude_min))
      throw wpg::InvalidArgument("--magnitude-max must be >= --magnitude-min");

    const DiagonalBowl bowl{Eigen::Map<const VectorX>(hessian.data(), n)};
    const VectorX w0 = Eigen::Map<const VectorX>(point.data(), n);
    const VectorX gradient = bowl.hessian.cwiseProduct(w0);  // exact
    const bool isotropic = (bowl.hessian.array() == hessian.front()).all();
    std::vector<double> magnitudes;
    for (int i = 0; i < steps; ++i) {
      magnitudes.push_back(steps == 1
                               ? magnitude_min
                               : magnitude_min * std::pow(magnitude_max / magnitude_min,
                                                          static_cast<double>(i) / (steps - 1)));
    }
    std::vector<double> noise_stds;
    for (double v : noise_vars)
      noise_stds.push_back(std::sqrt(v));

    std::ofstream file;
    if (!csv.empty()) {
      file.open(csv);
      if (!file)
        throw std::runtime_error("cannot open " + csv + " for writing");
    }
    std::ostream& out = csv.empty() ? std::cout : file;
    out << "sampler,dim,noise_var,magnitude,snr_mc,snr_mc_low,snr_mc_high,snr_analytic,samples\n";

    // Estimates of one sampler's points `first`, ... (rows in output order: noise, then
    // magnitude) from `count` samples each: the whole grid in one sweep with common random
    // numbers, or the one point `first` by its own run.
    const std::size_t points = noise_vars.size() * magnitudes.size();
    auto estimate = [&](const std::string& sampler, std::uint64_t sampler_index, std::size_t first,
                        std::uint64_t count) {
      wpg::snr::MonteCarloParams<wpg::Dynamic> params{.samples = count,
                                                      .threads = threads,
                                                      .baseline = bowl(w0) - baseline_error,
                                                      .gradient = gradient,
                                                      .exact_noise = exact_noise,
                                                      .control_variates = control_variates,
                                                      .kernel = *wpg::snr::kernel_named(kernel)};
      const double rms_to_sigma = 1.0 / std::sqrt(static_cast<double>(n));
      std::vector<wpg::snr::Estimate> rows;
      if (common) {
        params.seed = seed + sampler_index;
        const auto sweep =
            sampler == "shell"
                ? wpg::snr::monte_carlo_sweep(wpg::ShellSampler<>(n, 1.0), bowl, w0, magnitudes,
                                              noise_stds, params)
                : wpg::snr::monte_carlo_sweep(wpg::GaussianSampler<>(n, rms_to_sigma), bowl, w0,
                                              magnitudes, noise_stds, params);
        for (std::size_t j = 0; j < noise_stds.size(); ++j) {
          for (std::size_t k = 0; k < magnitudes.size(); ++k)
            rows.push_back(sweep.at(k, j).snr);
        }
        return rows;
      }
      const double magnitude = magnitudes[first % magnitudes.size()];
      params.seed = seed + sampler_index * points + first;
      params.noise_std = noise_stds[first / magnitudes.size()];
      rows.push_back(
          (sampler == "shell"
               ? wpg::snr::monte_carlo(wpg::ShellSampler<>(n, magnitude), bowl, w0, params)
               : wpg::snr::monte_carlo(wpg::GaussianSampler<>(n, magnitude * rms_to_sigma), bowl,
                                       w0, params))
              .snr);
      return rows;
    };
    // The relative half-width of the widest row.
    auto widest = [](const std::vector<wpg::snr::Estimate>& rows) {
      double worst = 0.0;
      for (const auto& e : rows)
        worst = std::max(worst, 0.5 * (e.high - e.low) / std::abs(e.value));
      return worst;
    };

    Progress progress("wpg-snr-curves: points", samplers.size() * points);
    for (std::size_t si = 0; si < samplers.size(); ++si) {
      const std::string& sampler = samplers[si];
      for (std::size_t first = 0; first < points;) {
        std::uint64_t count = samples;
        std::vector<wpg::snr::Estimate> rows = estimate(sampler, si, first, count);
        // --precision: rerun with the sample count the widest row needs (half-widths shrink as
        // 1/sqrt(samples)), 10 % more and at least twice as many, until it is met or capped.
        while (precision > 0.0 && widest(rows) > precision && count < max_samples) {
          const double ratio = widest(rows) / precision;
          const double wanted = 1.1 * static_cast<double>(count) * ratio * ratio;
          count = static_cast<std::uint64_t>(
              std::min(static_cast<double>(max_samples),
                       std::max(2.0 * static_cast<double>(count), wanted)));
          rows = estimate(sampler, si, first, count);
        }
        for (const wpg::snr::Estimate& e : rows) {
          const double noise_var = noise_vars[first / magnitudes.size()];
          const double magnitude = magnitudes[first % magnitudes.size()];
          const wpg::snr::QuadraticModel model{.dim = n,
                                               .gradient_norm = gradient.norm(),
                                               .curvature = hessian.front(),
                                               .noise_variance = noise_var,
                                               .baseline_error = baseline_error};
          out << sampler << ',' << dim << ',' << text(noise_var) << ',' << text(magnitude) << ','
              << text(e.value) << ',' << text(e.low) << ',' << text(e.high) << ',';
          if (isotropic) {
            const double sigma = magnitude / std::sqrt(static_cast<double>(n));
            out << text(wpg::snr::snr(sampler == "shell"
                                          ? wpg::snr::shell_update_power(model, magnitude)
                                          : wpg::snr::gaussian_update_power(model, sigma)));
          }
          out << ',' << count << '\n';
          progress.advance();
          ++first;
        }
      }
    }
    out.flush();
    if (!out)
      throw std::runtime_error("writing the CSV failed");
  } catch (const wpg::InvalidArgument& e) {  // a flag's value, found by wpg or by the checks above
    std::cerr << "wpg-snr-curves: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "wpg-snr-curves: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
