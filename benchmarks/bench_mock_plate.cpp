// MockPlate speed: simulated seconds per wall second on one core (target >= 5,000x), and heap
// allocations per flap once running (target 0, counted by a replaced operator new). The
// NoiseFreeSine case also reports the truth that benchmarks/mock_plate_reference.py reproduces
// with numpy and times against, as a ratio:
//
//   /usr/bin/python3 benchmarks/mock_plate_reference.py build/release/benchmarks/bench_mock_plate
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "../tests/support/allocation_counter.hpp"
#include <wpg/wpg.hpp>

namespace {

/// Runs one-flap trials of `setpoints` back to back, as online learning does (paper sec. 6.3).
void run_flaps(benchmark::State& state, const wpg::MockPlateParams& params,
               const std::vector<double>& setpoints) {
  wpg::MockPlate plate(params);
  wpg::StrokeRecord record;
  const wpg::RunRequest request{.period_s = 1.0, .periods = 1, .settling_periods = 15};
  if (!plate.run(setpoints, request, record))  // settle, and size the record
    state.SkipWithError("settling run faulted");
  const wpg::MockPlateTruth settled = plate.truth();
  const wpg::RunRequest flap{.period_s = 1.0, .periods = 1, .settling_periods = 0};
  const long allocations_before = wpg::testing::allocation_count();
  for (auto _ : state) {
    const wpg::RigStatus status = plate.run(setpoints, flap, record);
    benchmark::DoNotOptimize(record.force_n.data());
    if (!status)
      state.SkipWithError("run faulted");
  }
  const long allocations = wpg::testing::allocation_count() - allocations_before;
  state.counters["real_time_factor"] = benchmark::Counter(
      1.0 /* simulated s per flap */, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["allocations_per_flap"] =
      static_cast<double>(allocations) / static_cast<double>(state.iterations());
  // The steady trial after 15 settling periods, for the numpy cross-check.
  state.counters["settled_energy_j"] = settled.energy_j;
  state.counters["settled_distance_rad"] = settled.distance_rad;
}

std::vector<double> triangle_setpoints() {
  const wpg::SymmetricStroke stroke;
  const auto z = stroke.waveform(wpg::SymmetricStroke::triangle());
  std::vector<double> setpoints;
  wpg::sample_trajectory(z, z.period(), wpg::MockPlate().info(), setpoints);
  return setpoints;
}

std::vector<double> sine_setpoints() {
  std::vector<double> setpoints;
  wpg::sample_trajectory([](double t) { return 0.03 * std::sin(2.0 * std::numbers::pi * t); }, 1.0,
                         wpg::MockPlate().info(), setpoints);
  return setpoints;
}

void BM_MockPlate_OneFlap_Triangle(benchmark::State& state) {
  run_flaps(state, wpg::MockPlateParams{}, triangle_setpoints());
}
void BM_MockPlate_OneFlap_NoiseFreeSine(benchmark::State& state) {
  run_flaps(state, wpg::MockPlateParams{}.noise_free(), sine_setpoints());
}

}  // namespace

BENCHMARK(BM_MockPlate_OneFlap_Triangle)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MockPlate_OneFlap_NoiseFreeSine)->Unit(benchmark::kMicrosecond);
