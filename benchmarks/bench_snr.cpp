// Throughput of wpg::snr::monte_carlo (samples/s) for N = 2 and 5, shell and Gaussian, 1 and 2
// threads, against three estimates of the machine's limit for the same per-sample work:
//  - BM_Limit_RngWords: only the xoshiro256++ words one sample consumes (N + 1), no arithmetic;
//  - BM_Limit_Fused: the N + 1 ziggurat normals and the estimator's arithmetic for one sample,
//    hand-fused in one loop with the direction and the cost inlined (no sampler, no callable);
//  - BM_Limit_SimdNormals (Limit/simd_normals): the fastest exact normals built here, SIMD
//    xoshiro256++ lanes and the ziggurat's common path; N + 1 of them per sample bound any
//    estimator that draws its samples.
// benchmarks/snr_reference.py times a vectorised numpy implementation of the same estimator;
// benchmarks/run_snr_bench.sh runs both and prints the ratios (docs/performance.md).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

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
    // The const overload: GCC 12 at -O3 loses the store before the "+m,r" asm of the non-const
    // one, which left the reported "snr" counter stale (google/benchmark#903, GCC PR 92597).
    benchmark::DoNotOptimize(std::as_const(snr));
    ++params.seed;
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(kSamples) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["snr"] = snr;
}

// The non-quadratic workload of docs/performance.md, "Time to an interval": the quartic
// J(w) = |w|^2 + |w|^4 / 4 at w0 = e_1 (|grad J| = 3), same noise, magnitude and baseline as
// above, N = 5. On the bowl the shell's control-variate estimate is exact; here no mode reaches
// zero variance (docs/snr.md, "Variance reduction").
struct Quartic {
  double operator()(const wpg::Vector<5>& w) const {
    const double w2 = w.squaredNorm();
    return w2 + 0.25 * w2 * w2;
  }
};

// Throughput and the relative 95 % half-width reached, plain (noise drawn) or reduced
// (exact_noise + control_variates), with the default kernel (Kernel::automatic: AVX-512 where
// the CPU has it) or the portable one; benchmarks/run_snr_bench.sh turns them into the CPU time
// a +-1 % interval takes, (half-width / 1 %)^2 times the run's.
template <bool Shell, bool Reduced, wpg::snr::Kernel Kernel = wpg::snr::Kernel::automatic>
void BM_Quartic(benchmark::State& state) {
  const wpg::Vector<5> w0 = start_point<5>();
  wpg::snr::MonteCarloParams<5> params{.samples = kSamples,
                                       .seed = 1,
                                       .batches = 64,
                                       .threads = static_cast<unsigned>(state.range(0)),
                                       .noise_std = kNoiseStd,
                                       .exact_noise = Reduced,
                                       .control_variates = Reduced,
                                       .kernel = Kernel};
  params.gradient = 3.0 * w0;
  wpg::snr::MonteCarloResult r;
  for (auto _ : state) {
    if constexpr (Shell) {
      r = wpg::snr::monte_carlo(wpg::ShellSampler<5>(kMagnitude), Quartic{}, w0, params);
    } else {
      r = wpg::snr::monte_carlo(wpg::GaussianSampler<5>(kMagnitude / std::sqrt(5.0)), Quartic{}, w0,
                                params);
    }
    benchmark::DoNotOptimize(std::as_const(r.snr.value));
    ++params.seed;
  }
  const wpg::snr::Estimate& e = r.snr;
  state.counters["avx512"] = r.kernel == wpg::snr::Kernel::avx512 ? 1.0 : 0.0;
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(kSamples) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["relative_half_width"] = 1.96 * e.standard_error / e.value;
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

// GCC/Clang vector extensions, mapped onto the target's SIMD (two SSE2 registers each on baseline
// x86-64, one AVX2 register with -march=native). Only ever locals, so no function's ABI depends
// on the target.
typedef std::uint64_t U64x4 __attribute__((vector_size(32)));
typedef std::int64_t I64x4 __attribute__((vector_size(32)));
typedef double F64x4 __attribute__((vector_size(32)));

constexpr std::uint64_t kNormals = 1u << 22;

// A floor for exact double-precision normals on this machine: eight xoshiro256++ lanes in SIMD
// registers and the ziggurat's common path (one word, a table lookup, a multiply: 98.5 % of
// draws) four at a time. Rejected words are counted, not redrawn, so this undercuts any exact
// ziggurat; a sample needs N + 1 normals, which bounds the estimator's rate from above.
void BM_Limit_SimdNormals(benchmark::State& state) {
  constexpr std::size_t kVectors = 2;  // 8 lanes
  constexpr std::size_t kBlock = 256;  // normals per block: kBlock / 8 rounds of the lanes
  const auto& t = wpg::detail::normal_ziggurat();
  std::array<double, 256> limit{};
  for (std::size_t i = 0; i < limit.size(); ++i)
    limit[i] = static_cast<double>(t.k[i]);
  wpg::Rng seed(1);
  U64x4 a[kVectors], b[kVectors], c[kVectors], d[kVectors];
  for (std::size_t v = 0; v < kVectors; ++v) {
    for (int l = 0; l < 4; ++l) {
      a[v][l] = seed();
      b[v][l] = seed();
      c[v][l] = seed();
      d[v][l] = seed();
    }
  }
  alignas(64) std::array<std::uint64_t, kBlock> bits{};
  alignas(64) std::array<double, kBlock> normals{};
  std::int64_t rejected = 0;
  double checksum = 0.0;
  for (auto _ : state) {
    for (std::uint64_t block = 0; block < kNormals / kBlock; ++block) {
      for (std::size_t r = 0; r < kBlock / (4 * kVectors); ++r) {
        for (std::size_t v = 0; v < kVectors; ++v) {  // xoshiro256++, as wpg::Rng
          const U64x4 sum = a[v] + d[v];
          const U64x4 word = ((sum << 23) | (sum >> 41)) + a[v];
          std::memcpy(bits.data() + (r * kVectors + v) * 4, &word, sizeof(word));
          const U64x4 shifted = b[v] << 17;
          c[v] ^= a[v];
          d[v] ^= b[v];
          b[v] ^= c[v];
          a[v] ^= d[v];
          c[v] ^= shifted;
          d[v] = (d[v] << 45) | (d[v] >> 19);
        }
      }
      for (std::size_t k = 0; k < kBlock; k += 4) {  // detail::standard_normal's common path
        U64x4 u;
        std::memcpy(&u, bits.data() + k, sizeof(u));
        const U64x4 layer = u & 0xff;
        const U64x4 magnitude = u >> 12;
        const F64x4 width = {t.w[layer[0]], t.w[layer[1]], t.w[layer[2]], t.w[layer[3]]};
        const F64x4 bound = {limit[layer[0]], limit[layer[1]], limit[layer[2]], limit[layer[3]]};
        // magnitude < 2^52 converts exactly: set it as the mantissa of 2^52, subtract 2^52.
        const F64x4 x = __builtin_bit_cast(F64x4, magnitude | 0x4330000000000000ULL) - 0x1.0p52;
        const U64x4 value = __builtin_bit_cast(U64x4, x * width) ^ ((u & 0x100) << 55);
        std::memcpy(normals.data() + k, &value, sizeof(value));
        const I64x4 out = x >= bound;  // -1 where the word falls outside the quick accept
        rejected -= out[0] + out[1] + out[2] + out[3];
      }
      checksum += normals[block % kBlock];
    }
    benchmark::DoNotOptimize(std::as_const(checksum));
  }
  const double drawn = static_cast<double>(kNormals) * static_cast<double>(state.iterations());
  state.counters["normals_per_s"] = benchmark::Counter(drawn, benchmark::Counter::kIsRate);
  state.counters["rejected"] = static_cast<double>(rejected) / drawn;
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
BENCHMARK(BM_Quartic<true, false>)
    ->Name("Quartic/plain/shell/N:5")
    ->Arg(1)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quartic<false, false>)
    ->Name("Quartic/plain/gaussian/N:5")
    ->Arg(1)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quartic<true, true>)
    ->Name("Quartic/reduced/shell/N:5")
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quartic<false, true>)
    ->Name("Quartic/reduced/gaussian/N:5")
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quartic<true, true, wpg::snr::Kernel::portable>)
    ->Name("Quartic/reduced/shell/N:5/portable")
    ->Arg(1)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quartic<false, true, wpg::snr::Kernel::portable>)
    ->Name("Quartic/reduced/gaussian/N:5/portable")
    ->Arg(1)
    ->ArgName("threads")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_RngWords<2>)->Name("Limit/rng_words/N:2")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_RngWords<5>)->Name("Limit/rng_words/N:5")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_SimdNormals)->Name("Limit/simd_normals")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<2, true>)->Name("Limit/fused/shell/N:2")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<2, false>)
    ->Name("Limit/fused/gaussian/N:2")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<5, true>)->Name("Limit/fused/shell/N:5")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit_Fused<5, false>)
    ->Name("Limit/fused/gaussian/N:5")
    ->Unit(benchmark::kMillisecond);

}  // namespace
