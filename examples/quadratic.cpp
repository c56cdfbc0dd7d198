// wpg-quadratic: weight perturbation with shell or Gaussian sampling on a noisy quadratic bowl
// J(w) = |w - w*|^2 + v, v ~ N(0, noise_sd^2). Prints one CSV row per update.
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "wpg_tool.hpp"
#include <wpg/wpg.hpp>

namespace {

template <class Sampler>
int run(Sampler sampler, double learning_rate, double noise_sd, int trials, std::uint64_t seed) {
  constexpr int kN = 5;
  const wpg::Vector<kN> target = wpg::Vector<kN>::LinSpaced(-1.0, 1.0);
  auto cost = [&](const wpg::Vector<kN>& w) { return (w - target).squaredNorm(); };
  wpg::WeightPerturbation<Sampler> wp(wpg::Vector<kN>::Constant(2.0), sampler,
                                      {.learning_rate = learning_rate});
  wpg::Rng rng(seed);
  wpg::Rng noise_rng(seed + 1);
  std::cout << "trial,cost,noisy_cost,baseline\n";
  for (int t = 1; t <= trials; ++t) {
    const auto& candidate = wp.ask(rng);
    const double noisy =
        cost(candidate) + noise_sd * wpg::detail::standard_normal_pair(noise_rng)[0];
    wp.tell(noisy);
    std::cout << t << ',' << cost(wp.parameters()) << ',' << noisy << ',' << wp.last_baseline()
              << '\n';
  }
  std::fprintf(stderr, "final cost %.3g after %d trials (started at %.3g)\n", cost(wp.parameters()),
               trials, cost(wpg::Vector<kN>::Constant(2.0)));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{
      "wpg-quadratic: weight perturbation on a noisy 5-D quadratic bowl; CSV on stdout."};
  app.describe("wpg-quadratic",
               {"wpg-quadratic > quadratic.csv",
                "wpg-quadratic --sampler gaussian --noise 0.1 --trials 500 > gaussian.csv"});
  std::string sampler = "shell";
  double magnitude = 0.2;
  double learning_rate = 0.5;
  double noise_sd = 0.01;
  int trials = 2000;
  std::uint64_t seed = 1;
  app.add_option("--sampler", sampler, "shell or gaussian")
      ->check(wpg_tool::one_of({"shell", "gaussian"}))
      ->capture_default_str();
  app.add_option("--magnitude", magnitude, "RMS norm of z: the shell radius, or sigma*sqrt(5)")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--learning-rate", learning_rate, "eta")
      ->check(wpg_tool::positive())
      ->capture_default_str();
  app.add_option("--noise", noise_sd, "standard deviation of the additive measurement noise")
      ->check(wpg_tool::non_negative())
      ->capture_default_str();
  app.add_option("--trials", trials, "number of trials")
      ->check(wpg_tool::whole(1))
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  }
  try {
    if (sampler == "shell")
      return run(wpg::ShellSampler<5>(magnitude), learning_rate, noise_sd, trials, seed);
    return run(wpg::GaussianSampler<5>(magnitude / std::sqrt(5.0)), learning_rate, noise_sd, trials,
               seed);
  } catch (const wpg::InvalidArgument& e) {  // a value the library refuses: a usage error
    std::fprintf(stderr, "wpg-quadratic: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wpg-quadratic: %s\n", e.what());
    return 1;
  }
}
