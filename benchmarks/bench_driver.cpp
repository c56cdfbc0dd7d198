// PlateDriver on loopback TCP against an in-process RigEmulator (the engine of wpg-rig-sim):
// - CommandRoundTrip: one acknowledged command (clear_fault on a healthy rig: a no-op for the
//   plate), i.e. frame out, rig handles it, ack back;
// - SampleThroughput: recorded samples per second through run(), plate simulation included;
// - OneFlap: a one-flap (1 s, 1000-sample) trial through the driver against the same trial on an
//   in-process MockPlate; counter overhead_ms is the difference, the cost of the link;
// - OneFlapRealtime: the same trial with the emulator paced like the real rig; overhead_ms is
//   the wall time beyond the 1 s flap itself.
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include <wpg/driver.hpp>
#include <wpg/wpg.hpp>

namespace {

using Clock = std::chrono::steady_clock;

class Emulator {
 public:
  explicit Emulator(wpg::RigEmulatorParams params)
      : m_emulator(params), m_thread([this] { m_emulator.serve(m_listener, m_stop); }) {}
  ~Emulator() {
    m_stop = true;
    m_thread.join();
  }
  std::string address() const { return m_listener.address(); }

 private:
  wpg::RigEmulator m_emulator;
  wpg::TcpListener m_listener;
  std::atomic<bool> m_stop{false};
  std::thread m_thread;
};

std::vector<double> sine(const wpg::RigInfo& info, double period_s) {
  std::vector<double> z;
  wpg::sample_trajectory(
      [&](double t) { return 0.02 * std::sin(2.0 * std::numbers::pi * t / period_s); }, period_s,
      info, z);
  return z;
}

void CommandRoundTrip(benchmark::State& state) {
  Emulator emu({});
  wpg::PlateDriver driver = wpg::PlateDriver::open(emu.address());
  for (auto _ : state) {
    const wpg::RigStatus s = driver.clear_fault();
    if (!s.ok())
      state.SkipWithError(s.fault().detail.c_str());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(CommandRoundTrip)->Unit(benchmark::kMicrosecond)->UseRealTime();

void SampleThroughput(benchmark::State& state) {
  Emulator emu({});
  wpg::PlateDriver driver = wpg::PlateDriver::open(emu.address());
  const auto z = sine(driver.info(), 1.0);
  const wpg::RunRequest request{.period_s = 1.0, .periods = 10};
  wpg::StrokeRecord record;
  for (auto _ : state) {
    const wpg::RigStatus s = driver.run(z, request, record);
    if (!s.ok())
      state.SkipWithError(s.fault().detail.c_str());
  }
  state.SetItemsProcessed(state.iterations() * record.size());
}
BENCHMARK(SampleThroughput)->Unit(benchmark::kMillisecond)->UseRealTime();

void MockPlateThroughput(benchmark::State& state) {
  wpg::MockPlate plate;
  const auto z = sine(plate.info(), 1.0);
  const wpg::RunRequest request{.period_s = 1.0, .periods = 10};
  wpg::StrokeRecord record;
  for (auto _ : state)
    benchmark::DoNotOptimize(plate.run(z, request, record).ok());
  state.SetItemsProcessed(state.iterations() * record.size());
}
BENCHMARK(MockPlateThroughput)->Unit(benchmark::kMillisecond)->UseRealTime();

void OneFlap(benchmark::State& state) {
  Emulator emu({});
  wpg::PlateDriver driver = wpg::PlateDriver::open(emu.address());
  wpg::MockPlate plate;
  const auto z = sine(driver.info(), 1.0);
  wpg::StrokeRecord record;
  double driver_s = 0.0, mock_s = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const wpg::RigStatus s = driver.run(z, {.period_s = 1.0}, record);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(plate.run(z, {.period_s = 1.0}, record).ok());
    const auto t2 = Clock::now();
    if (!s.ok())
      state.SkipWithError(s.fault().detail.c_str());
    driver_s += std::chrono::duration<double>(t1 - t0).count();
    mock_s += std::chrono::duration<double>(t2 - t1).count();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["driver_ms"] = 1e3 * driver_s / n;
  state.counters["mock_ms"] = 1e3 * mock_s / n;
  state.counters["overhead_ms"] = 1e3 * (driver_s - mock_s) / n;
}
BENCHMARK(OneFlap)->Unit(benchmark::kMillisecond)->UseRealTime();

void OneFlapRealtime(benchmark::State& state) {
  Emulator emu({.realtime = true});
  wpg::PlateDriver driver = wpg::PlateDriver::open(emu.address());
  const auto z = sine(driver.info(), 1.0);
  wpg::StrokeRecord record;
  double total_s = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const wpg::RigStatus s = driver.run(z, {.period_s = 1.0}, record);
    total_s += std::chrono::duration<double>(Clock::now() - t0).count();
    if (!s.ok())
      state.SkipWithError(s.fault().detail.c_str());
  }
  state.counters["overhead_ms"] = 1e3 * (total_s / static_cast<double>(state.iterations()) - 1.0);
}
BENCHMARK(OneFlapRealtime)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
