// The reward of one trial, filter included: CostOfTransport on a 1-second, 1 kHz record (the
// paper's one-flap trial). Target: <= 50 us. benchmarks/reward_reference.py runs this binary and
// the same computation in numpy/scipy, and prints the ratio (docs/performance.md, "Reward").
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include <wpg/reward/cost_of_transport.hpp>
#include <wpg/reward/lowpass.hpp>

namespace {

// The record of benchmarks/reward_reference.py, deterministic so both compute the same reward:
// z = A sin(w t) and x = 1.5 t + 0.1 sin(w t) quantised like the rig's encoders (10 um,
// 4096 counts per turn), F = c ż + 5 N plus two high-frequency tones standing in for load-cell
// noise.
wpg::StrokeRecord one_flap_record(int periods) {
  constexpr double kPi = std::numbers::pi;
  const double fs = 1000.0;
  const double w = 2.0 * kPi;
  const double z_quantum = 1e-5;
  const double x_quantum = 2.0 * kPi / 4096.0;
  wpg::StrokeRecord r;
  r.sample_rate_hz = fs;
  r.period_s = 1.0;
  r.periods = periods;
  r.resize(1000 * periods);
  for (wpg::Index i = 0; i < r.size(); ++i) {
    const double t = static_cast<double>(i) / fs;
    const double z = 0.05 * std::sin(w * t);
    r.z_command_m(i) = z;
    r.z_measured_m(i) = z_quantum * std::round(z / z_quantum);
    r.x_rad(i) = x_quantum * std::round((1.5 * t + 0.1 * std::sin(w * t)) / x_quantum);
    r.force_n(i) = 5.0 * 0.05 * w * std::cos(w * t) + 5.0 + 0.05 * std::sin(2.0 * kPi * 173.3 * t) +
                   0.03 * std::sin(2.0 * kPi * 311.7 * t);
  }
  return r;
}

void BM_RewardOneFlap(benchmark::State& state) {
  const wpg::StrokeRecord record = one_flap_record(static_cast<int>(state.range(0)));
  wpg::CostOfTransport cot;            // defaults: order-4 20 Hz filter, tare over whole periods
  double reward = cot.reward(record);  // warm-up: sizes the scratch buffers
  for (auto _ : state) {
    reward = cot.reward(record);
    benchmark::DoNotOptimize(reward);
  }
  state.counters["reward"] = reward;
  state.counters["samples"] = static_cast<double>(record.size());
}
// On a shared machine the minimum over repetitions (--benchmark_repetitions=N) is the figure
// least disturbed by other load.
double minimum(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

BENCHMARK(BM_RewardOneFlap)
    ->Arg(1)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", minimum);

void BM_ZeroPhaseLowPass(benchmark::State& state) {
  const wpg::StrokeRecord record = one_flap_record(static_cast<int>(state.range(0)));
  wpg::ZeroPhaseLowPass filter;
  Eigen::VectorXd out(record.size());
  filter.apply(record.force_n, out);
  for (auto _ : state) {
    filter.apply(record.force_n, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ZeroPhaseLowPass)
    ->Arg(1)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", minimum);

}  // namespace
