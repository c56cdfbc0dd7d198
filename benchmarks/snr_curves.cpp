// wpg-snr-curves: the SNR of the WP update (paper eq. (5)) against the sampling magnitude, by
// Monte-Carlo with a 95 % interval and, where one applies, the closed form (docs/snr.md).
// The defaults reproduce paper Fig. 4: N = 2, Hessian 2 I, noise variances 0 ... 0.65, at the
// point w0 = (1, 0) (|grad J| = 2; the paper does not give its point), for shell AND Gaussian.
//
//   wpg-snr-curves --csv docs/figures/snr_vs_magnitude.csv
//
// A bad flag or value is exit code 2, an unwritable CSV 1 (wpg_tool.hpp).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "progress.hpp"
#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

using VectorX = wpg::Vector<wpg::Dynamic>;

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
               {"wpg-snr-curves --csv docs/figures/snr_vs_magnitude.csv",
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
  app.add_option("--seed", seed, "Seed of the wpg::Rng (each point: seed + its index)")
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

    std::ofstream file;
    if (!csv.empty()) {
      file.open(csv);
      if (!file)
        throw std::runtime_error("cannot open " + csv + " for writing");
    }
    std::ostream& out = csv.empty() ? std::cout : file;
    out << "sampler,dim,noise_var,magnitude,snr_mc,snr_mc_low,snr_mc_high,snr_analytic\n";

    std::uint64_t point_index = 0;
    Progress progress("wpg-snr-curves: points",
                      samplers.size() * noise_vars.size() * static_cast<std::uint64_t>(steps));
    for (const std::string& sampler : samplers) {
      for (double noise_var : noise_vars) {
        const wpg::snr::QuadraticModel model{.dim = n,
                                             .gradient_norm = gradient.norm(),
                                             .curvature = hessian.front(),
                                             .noise_variance = noise_var,
                                             .baseline_error = baseline_error};
        for (int i = 0; i < steps; ++i) {
          const double magnitude =
              steps == 1 ? magnitude_min
                         : magnitude_min * std::pow(magnitude_max / magnitude_min,
                                                    static_cast<double>(i) / (steps - 1));
          wpg::snr::MonteCarloParams<wpg::Dynamic> params{.samples = samples,
                                                          .seed = seed + point_index++,
                                                          .threads = threads,
                                                          .noise_std = std::sqrt(noise_var),
                                                          .baseline = bowl(w0) - baseline_error,
                                                          .gradient = gradient};
          wpg::snr::MonteCarloResult r;
          std::optional<double> analytic;
          if (sampler == "shell") {
            r = wpg::snr::monte_carlo(wpg::ShellSampler<>(n, magnitude), bowl, w0, params);
            if (isotropic)
              analytic = wpg::snr::snr(wpg::snr::shell_update_power(model, magnitude));
          } else {
            const double sigma = magnitude / std::sqrt(static_cast<double>(n));
            r = wpg::snr::monte_carlo(wpg::GaussianSampler<>(n, sigma), bowl, w0, params);
            if (isotropic)
              analytic = wpg::snr::snr(wpg::snr::gaussian_update_power(model, sigma));
          }
          char line[256];
          std::snprintf(line, sizeof line, "%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g,", sampler.c_str(), dim,
                        noise_var, magnitude, r.snr.value, r.snr.low, r.snr.high);
          out << line;
          if (analytic) {
            std::snprintf(line, sizeof line, "%.6g", *analytic);
            out << line;
          }
          out << '\n';
          progress.advance();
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
