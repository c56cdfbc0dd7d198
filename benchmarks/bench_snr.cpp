// Throughput of wpg::snr::monte_carlo (samples/s) for N = 2 and 5, shell and Gaussian, 1 and 2
// threads, against two estimates of the machine's limit for the same per-sample work:
//  - BM_Limit_RngWords: only the xoshiro256++ words one sample consumes (N + 1), no arithmetic;
//  - BM_Limit_Fused: the N + 1 ziggurat normals and the estimator's arithmetic for one sample,
//    hand-fused in one loop with the direction and the cost inlined (no sampler, no callable).
// benchmarks/snr_reference.py times a vectorised numpy implementation of the same estimator;
// benchmarks/run_snr_bench.py runs both and prints the ratios (docs/performance.md).
#include <cmath>
#include <cstdint>

#include <benchmark/benchmark.h>

#include <wpg/wpg.hpp>

namespace {

// The workload of docs/performance.md: the Fig. 4 bowl J(w) = |w|^2 (Hessian 2 I) at
// w0 = (1, 0, ...), noise variance 0.3, magnitude 0.8 (RMS), baseline J(w0).
constexpr double kCurvature = 2.0;
constexpr double kNoiseStd = 0.5477225575051661;  // sqrt(0.3)
constexpr double kMagnitude = 0.8;
constexpr std::uint64_t kSamples = 1u << 20;

template <int N>
struct Bowl {
  double operator()(const wpg::Vector<N>& w) const { return 0.5 * kCurvature * w.squaredNorm(); }
};

template <int N>
wpg::Vector<N> start_point() {
  wpg::Vector<N> w0 = wpg::Vector<N>::Zero();
  w0(0) = 1.0;
  return w0;
}

template <int N, bool Shell>
void BM_MonteCarlo(benchmark::State& state) {
  const wpg::Vector<N> w0 = start_point<N>();
  wpg::snr::MonteCarloParams<N> params{.samples = kSamples,
                                       .seed = 1,
                                       .batches = 64,
                                       .threads = static_cast<unsigned>(state.range(0)),
                                       .noise_std = kNoiseStd};
  params.gradient = kCurvature * w0;
  double snr = 0.0;
  for (auto _ : state) {
    if constexpr (Shell) {
      snr =
          wpg::snr::monte_carlo(wpg::ShellSampler<N>(kMagnitude), Bowl<N>{}, w0, params).snr.value;
    } else {
      snr = wpg::snr::monte_carlo(wpg::GaussianSampler<N>(kMagnitude / std::sqrt(double{N})),
                                  Bowl<N>{}, w0, params)
                .snr.value;
    }
    benchmark::DoNotOptimize(snr);
    ++params.seed;
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(kSamples) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["snr"] = snr;
}

template <int N>
void BM_Limit_RngWords(benchmark::State& state) {
  wpg::Rng rng(1);
  std::uint64_t acc = 0;
  for (auto _ : state) {
    for (std::uint64_t i = 0; i < kSamples; ++i) {
      for (int k = 0; k <= N; ++k)
        acc ^= rng();
    }
    benchmark::DoNotOptimize(acc);
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(kSamples) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

template <int N, bool Shell>
void BM_Limit_Fused(benchmark::State& state) {
  wpg::Rng rng(1);
  const auto& normal = wpg::detail::normal_ziggurat();
  const double scale = Shell ? kMagnitude : kMagnitude / std::sqrt(double{N});
  const double baseline = 0.5 * kCurvature;  // J(w0) at w0 = e_1
  for (auto _ : state) {
    double parallel = 0.0;
    double perpendicular = 0.0;
    double mean[N] = {};
    for (std::uint64_t i = 0; i < kSamples; ++i) {
      double z[N];
      double zz = 0.0;
      for (int k = 0; k < N; ++k) {
        z[k] = wpg::detail::standard_normal(rng, normal);
        zz += z[k] * z[k];
      }
      const double f = Shell ? scale / std::sqrt(zz) : scale;
      zz *= f * f;
      double w2 = zz + 2.0 * f * z[0] + 1.0;  // |w0 + z|^2 with w0 = e_1
      const double y =
          0.5 * kCurvature * w2 - baseline + kNoiseStd * wpg::detail::standard_normal(rng, normal);
      const double along = f * z[0];  // the gradient direction is e_1
      const double y2 = y * y;
      parallel += y2 * along * along;
      perpendicular += y2 * (zz - along * along);
      for (int k = 0; k < N; ++k)
        mean[k] += y * f * z[k];
    }
    benchmark::DoNotOptimize(parallel);
    benchmark::DoNotOptimize(perpendicular);
    benchmark::DoNotOptimize(mean);
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(kSamples) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

BENCHMARK(BM_MonteCarlo<2, true>)
    ->Name("MonteCarlo/shell/N:2")
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MonteCarlo<2, false>)
    ->Name("MonteCarlo/gaussian/N:2")
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MonteCarlo<5, true>)
    ->Name("MonteCarlo/shell/N:5")
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MonteCarlo<5, false>)
    ->Name("MonteCarlo/gaussian/N:5")
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_RngWords<2>)->Name("Limit/rng_words/N:2")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_RngWords<5>)->Name("Limit/rng_words/N:5")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<2, true>)->Name("Limit/fused/shell/N:2")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<2, false>)
    ->Name("Limit/fused/gaussian/N:2")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<5, true>)->Name("Limit/fused/shell/N:5")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<5, false>)
    ->Name("Limit/fused/gaussian/N:5")
    ->Unit(benchmark::kMillisecond);

}  // namespace
