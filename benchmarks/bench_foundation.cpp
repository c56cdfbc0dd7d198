// Microbenchmarks of the foundation: samplers, the WP ask/tell step and the stroke spline.
// Reproduce: bash benchmarks/run_foundation.sh (also runs the numpy reference).
#include <benchmark/benchmark.h>

#include <wpg/wpg.hpp>

namespace {

using V5 = wpg::Vector<5>;

template <class Sampler>
void draws(benchmark::State& state, Sampler sampler) {
  wpg::Rng rng(1);
  wpg::Vector<Sampler::Dim> z;
  for (auto _ : state) {
    sampler.draw(rng, z);
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_ShellDraw5(benchmark::State& s) {
  draws(s, wpg::ShellSampler<5>(0.1));
}
void BM_GaussianDraw5(benchmark::State& s) {
  draws(s, wpg::GaussianSampler<5>(0.1));
}
BENCHMARK(BM_ShellDraw5);
BENCHMARK(BM_GaussianDraw5);

// One ask + tell with a cheap cost, so the figure is the optimiser's own overhead.
template <class Sampler, class Baseline>
void ask_tell(benchmark::State& state, Sampler sampler) {
  wpg::WeightPerturbation<Sampler, Baseline> wp(V5::Constant(1.0), sampler,
                                                {.learning_rate = 1e-3, .fixed_norm = 2.0});
  wpg::Rng rng(2);
  for (auto _ : state) {
    const auto& w = wp.ask(rng);
    wp.tell(w.squaredNorm());
  }
  benchmark::DoNotOptimize(wp.parameters().data());
  state.SetItemsProcessed(state.iterations());
}
void BM_AskTellShell5(benchmark::State& s) {
  ask_tell<wpg::ShellSampler<5>, wpg::MovingAverageBaseline>(s, wpg::ShellSampler<5>(0.1));
}
void BM_AskTellGaussian5(benchmark::State& s) {
  ask_tell<wpg::GaussianSampler<5>, wpg::MovingAverageBaseline>(s, wpg::GaussianSampler<5>(0.1));
}
BENCHMARK(BM_AskTellShell5);
BENCHMARK(BM_AskTellGaussian5);

// Building a stroke waveform: spline fit plus its exact peak.
void BM_StrokeWaveform(benchmark::State& state) {
  const wpg::SymmetricStroke stroke;
  V5 w = wpg::SymmetricStroke::sine();
  for (auto _ : state) {
    w(0) += 1e-9;
    auto z = stroke.waveform(w);
    benchmark::DoNotOptimize(&z);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StrokeWaveform);

// Evaluating the spline: position and velocity at 1000 times (one 1 kHz period).
void BM_SplineEvaluate1000(benchmark::State& state) {
  const auto z = wpg::SymmetricStroke().waveform(wpg::SymmetricStroke::sine());
  for (auto _ : state) {
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i)
      sum += z(i * 1e-3) + z.velocity(i * 1e-3);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_SplineEvaluate1000);

}  // namespace
