// A downstream project: includes the umbrella header, learns a 5-D quadratic with shell WP, and
// exits non-zero unless it converged.
#include <cstdio>

#include <wpg/wpg.hpp>

int main() {
  using V = wpg::Vector<5>;
  const V target(0.1, -0.2, 0.3, -0.4, 0.5);
  const auto cost = [&](const V& w) { return (w - target).squaredNorm(); };
  wpg::WeightPerturbation<wpg::ShellSampler<5>, wpg::EvaluatedBaseline> wp(
      V::Zero(), wpg::ShellSampler<5>(0.05), {.learning_rate = 1.0});
  wpg::Rng rng(2026);
  for (int i = 0; i < 20000; ++i)
    wp.tell(cost(wp.ask(rng)));
  const double final_cost = cost(wp.parameters());
  std::printf("wpg consumer: cost %.3g -> %.3g\n", cost(V::Zero()), final_cost);
  return final_cost < 1e-3 * cost(V::Zero()) ? 0 : 1;
}
