// One RigInterface conformance suite, run against MockPlate in-process, against PlateDriver
// talking to a RigEmulator (the engine of wpg-rig-sim) over TCP and over a pseudo-terminal, and
// against PlateDriver talking to the rig firmware in QEMU; then one test per fault scenario, the
// equivalence of learning through the driver with learning on the in-process MockPlate, and the
// firmware's own scenarios.
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "support/allocation_counter.hpp"
#include "support/error_message.hpp"
#include "support/qemu_firmware.hpp"
#include "support/temp_dir.hpp"
#include <wpg/driver.hpp>
#include <wpg/wpg.hpp>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using wpg::PlateDriver;
using wpg::RigEmulatorParams;
using wpg::RigFaultCode;
using wpg::testing::expect_invalid_argument;
using wpg::testing::read;
using wpg::testing::TempDir;

constexpr std::uint64_t kSeed = 11;

/// A RigEmulator serving a loopback TCP port on its own thread.
class TcpEmulator {
 public:
  explicit TcpEmulator(RigEmulatorParams params = {.plate = {.seed = kSeed}})
      : m_emulator(params), m_thread([this] { m_emulator.serve(m_listener, m_stop); }) {}
  ~TcpEmulator() { halt(); }
  std::string address() const { return m_listener.address(); }
  /// Stops the thread; afterwards plate() may be read.
  void halt() {
    m_stop = true;
    if (m_thread.joinable())
      m_thread.join();
  }
  const wpg::MockPlate& plate() const { return m_emulator.plate(); }

 private:
  wpg::RigEmulator m_emulator;
  wpg::TcpListener m_listener;
  std::atomic<bool> m_stop{false};
  std::thread m_thread;
};

/// A RigEmulator serving a pseudo-terminal on its own thread.
class PtyEmulator {
 public:
  explicit PtyEmulator(RigEmulatorParams params = {.plate = {.seed = kSeed}})
      : m_emulator(params),
        m_pty(wpg::open_pty()),
        m_link(std::move(m_pty.master)),
        m_thread([this] {
          while (!m_stop)
            m_emulator.serve(m_link, m_stop);
        }) {}
  ~PtyEmulator() {
    m_stop = true;
    m_thread.join();
  }
  std::string address() const { return "serial:" + m_pty.path + "@115200"; }

 private:
  wpg::RigEmulator m_emulator;
  wpg::Pty m_pty;
  wpg::RigLink m_link;
  std::atomic<bool> m_stop{false};
  std::thread m_thread;
};

// ----- the rigs under the conformance suite -----

// kMockPlant: the rig is a MockPlate, so its records must equal the in-process mock's bit for bit.
struct MockRig {
  static constexpr bool kMockPlant = true;
  wpg::MockPlate plate{{.seed = kSeed}};
  wpg::MockPlate& rig() { return plate; }
};
struct TcpDriverRig {
  static constexpr bool kMockPlant = true;
  TcpEmulator emulator;
  PlateDriver driver = PlateDriver::open(emulator.address());
  PlateDriver& rig() { return driver; }
};
struct PtyDriverRig {
  static constexpr bool kMockPlant = true;
  PtyEmulator emulator;
  PlateDriver driver = PlateDriver::open(emulator.address());
  PlateDriver& rig() { return driver; }
};
/// The driver's deadlines for the firmware in QEMU: three times the defaults, as an emulated
/// CPU on a loaded host can stall for a few hundred milliseconds (docs/firmware.md, "Tests").
constexpr wpg::PlateDriverParams kQemuDriver{.connect_timeout_ms = 5000,
                                             .reply_timeout_ms = 300,
                                             .retries = 6,
                                             .silence_timeout_ms = 750,
                                             .heartbeat_period_ms = 20,
                                             .watchdog_ms = 600};
/// The rig firmware in QEMU (docs/firmware.md), when it is built: another plant, so its records
/// are checked by what every rig must give (the commands played, the heave tracking them), not
/// against the mock's.
struct FirmwareDriverRig {
  static constexpr bool kMockPlant = false;
  std::optional<wpg::testing::QemuFirmware> qemu;
  std::optional<PlateDriver> driver;
  FirmwareDriverRig() {
    if (wpg::testing::QemuFirmware::available()) {
      qemu.emplace();
      driver.emplace(PlateDriver::open(qemu->address(), kQemuDriver));
    }
  }
  PlateDriver& rig() { return *driver; }
};
constexpr const char* kNoFirmware =
    "the rig firmware is not built (it needs arm-none-eabi-gcc and qemu-system-arm)";

/// What the firmware announces at the hello (firmware/src/rig.h, docs/firmware.md): the mock's
/// plate and limits, but periods of at most 4 s, as its 64 KB of RAM hold 4000 setpoints.
const wpg::RigInfo kFirmwareInfo{.sample_rate_hz = 1000.0,
                                 .plate_mass_kg = 0.515,
                                 .lever_radius_m = 0.36,
                                 .limits = {.max_abs_z_m = 0.05,
                                            .max_abs_velocity_m_s = 1.0,
                                            .max_abs_acceleration_m_s2 = 40.0,
                                            .min_period_s = 0.2,
                                            .max_period_s = 4.0,
                                            .max_periods = 10000}};

/// One period of A sin(2 pi t / T) at the rig's rate.
std::vector<double> sine(const wpg::RigInfo& info, double amplitude_m, double period_s) {
  std::vector<double> z;
  wpg::sample_trajectory(
      [&](double t) { return amplitude_m * std::sin(2.0 * std::numbers::pi * t / period_s); },
      period_s, info, z);
  return z;
}

void expect_same_record(const wpg::StrokeRecord& a, const wpg::StrokeRecord& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.start_time_s, b.start_time_s);
  EXPECT_EQ(a.sample_rate_hz, b.sample_rate_hz);
  EXPECT_EQ(a.period_s, b.period_s);
  EXPECT_EQ(a.periods, b.periods);
  for (wpg::Index i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.z_command_m(i), b.z_command_m(i)) << i;
    ASSERT_EQ(a.z_measured_m(i), b.z_measured_m(i)) << i;
    ASSERT_EQ(a.x_rad(i), b.x_rad(i)) << i;
    ASSERT_EQ(a.force_n(i), b.force_n(i)) << i;
  }
}

template <class T>
class RigConformance : public ::testing::Test {
 protected:
  void SetUp() override {
    if constexpr (std::is_same_v<T, FirmwareDriverRig>) {
      if (!fixture.driver)
        GTEST_SKIP() << kNoFirmware;
    }
  }
  T fixture;
  /// The same plate in-process: every rig must produce its records bit for bit.
  wpg::MockPlate reference{{.seed = kSeed}};
};

using Rigs = ::testing::Types<MockRig, TcpDriverRig, PtyDriverRig, FirmwareDriverRig>;
class RigNames {
 public:
  template <class T>
  static std::string GetName(int) {
    if constexpr (std::is_same_v<T, MockRig>)
      return "MockPlate";
    else if constexpr (std::is_same_v<T, TcpDriverRig>)
      return "PlateDriverTcp";
    else if constexpr (std::is_same_v<T, PtyDriverRig>)
      return "PlateDriverPty";
    else
      return "PlateDriverFirmware";
  }
};
TYPED_TEST_SUITE(RigConformance, Rigs, RigNames);

TYPED_TEST(RigConformance, ReportsTheRigsInformationExactly) {
  auto& rig = this->fixture.rig();
  static_assert(wpg::RigInterface<std::remove_reference_t<decltype(rig)>>);
  const wpg::RigInfo& info = rig.info();
  const wpg::RigInfo& truth = TypeParam::kMockPlant ? this->reference.info() : kFirmwareInfo;
  EXPECT_NO_THROW(info.limits.validate());
  EXPECT_EQ(info.sample_rate_hz, truth.sample_rate_hz);
  EXPECT_EQ(info.plate_mass_kg, truth.plate_mass_kg);
  EXPECT_EQ(info.lever_radius_m, truth.lever_radius_m);
  EXPECT_EQ(info.limits.max_abs_z_m, truth.limits.max_abs_z_m);
  EXPECT_EQ(info.limits.max_abs_velocity_m_s, truth.limits.max_abs_velocity_m_s);
  EXPECT_EQ(info.limits.max_abs_acceleration_m_s2, truth.limits.max_abs_acceleration_m_s2);
  EXPECT_EQ(info.limits.min_period_s, truth.limits.min_period_s);
  EXPECT_EQ(info.limits.max_period_s, truth.limits.max_period_s);
  EXPECT_EQ(info.limits.max_periods, truth.limits.max_periods);
}

TYPED_TEST(RigConformance, RunRecordsThePeriodsAfterSettlingBitForBitAsTheMock) {
  auto& rig = this->fixture.rig();
  const auto z = sine(rig.info(), 0.02, 0.5);
  const wpg::RunRequest request{.period_s = 0.5, .periods = 2, .settling_periods = 1};
  wpg::StrokeRecord record, expected;
  for (int run = 0; run < 2; ++run) {  // the plate's state carries over between runs
    ASSERT_TRUE(rig.run(z, request, record).ok());
    ASSERT_TRUE(this->reference.run(z, request, expected).ok());
    ASSERT_EQ(record.size(), 1000);  // 2 recorded periods of 500 samples; settling not recorded
    EXPECT_NO_THROW(record.validate());
    for (wpg::Index i = 0; i < record.size(); ++i) {
      ASSERT_EQ(record.z_command_m(i), z[static_cast<std::size_t>(i) % z.size()]);
      ASSERT_LT(std::abs(record.z_measured_m(i) - record.z_command_m(i)), 0.01);
    }
    if constexpr (TypeParam::kMockPlant)
      expect_same_record(record, expected);
  }
  EXPECT_GT(record.start_time_s, 1.5);  // the second run's recording starts after 2.5 s played
}

TYPED_TEST(RigConformance, ReusesTheRecordsStorage) {
  auto& rig = this->fixture.rig();
  const auto z = sine(rig.info(), 0.02, 0.5);
  wpg::StrokeRecord record;
  ASSERT_TRUE(rig.run(z, {.period_s = 0.5}, record).ok());
  const double* data = record.force_n.data();
  ASSERT_TRUE(rig.run(z, {.period_s = 0.5}, record).ok());
  EXPECT_EQ(record.force_n.data(), data);
}

TYPED_TEST(RigConformance, RejectsATrajectoryBeyondTheLimitsBeforeAnythingMoves) {
  auto& rig = this->fixture.rig();
  wpg::StrokeRecord record, expected;
  const auto too_high = sine(rig.info(), 0.06, 0.5);  // max_abs_z_m = 0.05
  try {
    (void)rig.run(too_high, {.period_s = 0.5}, record);
    FAIL() << "no exception";
  } catch (const wpg::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_abs_z_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)rig.run(too_high, {.period_s = 0.25}, record), wpg::InvalidArgument);
  const auto z = sine(rig.info(), 0.02, 0.5);
  EXPECT_THROW((void)rig.run(z, {.period_s = 0.5, .periods = 0}, record), wpg::InvalidArgument);
  // Nothing moved: the next run matches a plate that never saw the bad ones.
  ASSERT_TRUE(rig.run(z, {.period_s = 0.5}, record).ok());
  ASSERT_TRUE(this->reference.run(z, {.period_s = 0.5}, expected).ok());
  if constexpr (TypeParam::kMockPlant)
    expect_same_record(record, expected);
}

TYPED_TEST(RigConformance, StopIsSafeAtAnyTimeAndParksTheHeave) {
  auto& rig = this->fixture.rig();
  EXPECT_TRUE(rig.stop().ok());
  // A cosine starts at +A: unreachable from rest at 0, reachable after... never; it needs a ramp.
  std::vector<double> z;
  wpg::sample_trajectory([](double t) { return 0.02 * std::cos(2.0 * std::numbers::pi * t / 0.5); },
                         0.5, rig.info(), z);
  wpg::StrokeRecord record;
  EXPECT_THROW((void)rig.run(z, {.period_s = 0.5}, record), wpg::InvalidArgument);
  const auto s = sine(rig.info(), 0.02, 0.5);
  ASSERT_TRUE(rig.run(s, {.period_s = 0.5}, record).ok());
  EXPECT_TRUE(rig.stop().ok());
  EXPECT_TRUE(rig.stop().ok());
  ASSERT_TRUE(rig.run(s, {.period_s = 0.5}, record).ok());
}

// ----- fault scenarios: PlateDriver against a faulty emulator over TCP -----

/// Short timeouts, so that every fault is reported within tens of milliseconds.
constexpr wpg::PlateDriverParams kFast{.connect_timeout_ms = 2000,
                                       .reply_timeout_ms = 20,
                                       .retries = 4,
                                       .silence_timeout_ms = 80,
                                       .heartbeat_period_ms = 5,
                                       .watchdog_ms = 40};

RigEmulatorParams faulty(RigEmulatorParams p) {
  p.plate = {.seed = kSeed};
  return p;
}

/// Runs `runs` one-period trials of 0.2 s and returns their outcomes, each timed.
struct Outcome {
  wpg::RigStatus status;
  double seconds;
};
std::vector<Outcome> run_trials(PlateDriver& driver, int runs, wpg::StrokeRecord& record) {
  const auto z = sine(driver.info(), 0.02, 0.2);
  std::vector<Outcome> out;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    wpg::RigStatus s = driver.run(z, {.period_s = 0.2}, record);
    out.push_back({std::move(s), std::chrono::duration<double>(Clock::now() - t0).count()});
  }
  return out;
}

/// The longest a failing run may take: every command's retries, then a silence timeout.
constexpr double kBound_s = 1.5;

/// Runs `runs` one-period trials of 0.2 s through `driver`, which must each succeed with the
/// record of the same trial on the in-process plate: a link that loses or corrupts frames costs
/// time, never a trial.
void expect_every_trial_as_the_mock(PlateDriver& driver, int runs) {
  wpg::MockPlate reference({.seed = kSeed});
  wpg::StrokeRecord record, expected;
  const auto z = sine(driver.info(), 0.02, 0.2);
  for (int i = 0; i < runs; ++i) {
    const wpg::RigStatus status = driver.run(z, {.period_s = 0.2}, record);
    ASSERT_TRUE(status.ok()) << "trial " << i << ": " << status.fault().detail;
    ASSERT_TRUE(reference.run(z, {.period_s = 0.2}, expected).ok());
    expect_same_record(record, expected);
  }
}

TEST(PlateDriverFaults, CorruptFramesAreDetectedAndRecovered) {
  TcpEmulator emu(faulty({.corrupt_rate = 0.05}));
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  expect_every_trial_as_the_mock(driver, 12);
  EXPECT_GT(driver.stats().bad_frames, 0u);
  EXPECT_EQ(driver.stats().lost_samples, 0u);
}

TEST(PlateDriverFaults, DroppedFramesAreRecoveredWithoutActingTwice) {
  TcpEmulator emu(faulty({.drop_rate = 0.05}));
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  expect_every_trial_as_the_mock(driver, 12);
  EXPECT_GT(driver.stats().retries + driver.stats().requested_samples, 0u);
  emu.halt();
  // Each trial plays 0.2 s on the plate's clock: a repeated start would have played it twice.
  EXPECT_NEAR(emu.plate().state().time_s, 12 * 0.2, 1e-9);
}

/// A TCP proxy on its own thread between one driver and a rig at `rig_address`, which passes the
/// host's frames on and drops each rig frame for which `drop(frame, start_seq)` is true, where
/// start_seq is the sequence number of the host's last Start (the id of its run).
class LinkLossProxy {
 public:
  using Rule = std::function<bool(const wpg::protocol::Frame&, std::uint32_t start_seq)>;
  LinkLossProxy(std::string rig_address, Rule drop)
      : m_rig_address(std::move(rig_address)),
        m_drop(std::move(drop)),
        m_thread([this] { pump(); }) {}
  ~LinkLossProxy() {
    m_stop = true;
    m_thread.join();
  }
  std::string address() const { return m_listener.address(); }
  int dropped() const { return m_dropped; }

 private:
  void pump() {
    wpg::RigLink host(m_listener.accept(Clock::now() + std::chrono::seconds(5)));
    wpg::RigLink rig(wpg::open_transport(m_rig_address, std::chrono::seconds(1)));
    wpg::protocol::Frame f;
    std::uint32_t start_seq = 0;
    while (!m_stop) {
      const auto soon = Clock::now() + std::chrono::milliseconds(1);
      wpg::IoStatus s = host.receive(f, soon);
      if (s == wpg::IoStatus::closed)
        return;
      if (s == wpg::IoStatus::ok) {
        if (std::holds_alternative<wpg::protocol::Start>(f.message))
          start_seq = f.seq;
        rig.send(f.message, f.seq, Clock::now() + std::chrono::seconds(1));
      }
      s = rig.receive(f, soon);
      if (s == wpg::IoStatus::closed)
        return;
      if (s != wpg::IoStatus::ok)
        continue;
      if (m_drop(f, start_seq))
        ++m_dropped;
      else
        host.send(f.message, f.seq, Clock::now() + std::chrono::seconds(1));
    }
  }

  wpg::TcpListener m_listener;
  std::string m_rig_address;
  Rule m_drop;
  std::atomic<int> m_dropped{0};
  std::atomic<bool> m_stop{false};
  std::thread m_thread;
};

TEST(PlateDriverFaults, ALostStartAckKeepsTheBatchesThatCameMeanwhile) {
  TcpEmulator emu;
  LinkLossProxy proxy(
      emu.address(), [once = true](const wpg::protocol::Frame& f, std::uint32_t start_seq) mutable {
        const auto* ack = std::get_if<wpg::protocol::Ack>(&f.message);
        const bool drop = once && ack != nullptr && start_seq != 0 && ack->command_seq == start_seq;
        once = once && !drop;
        return drop;
      });
  PlateDriver driver = PlateDriver::open(proxy.address(), kFast);
  expect_every_trial_as_the_mock(driver, 2);
  EXPECT_EQ(proxy.dropped(), 1);
  EXPECT_EQ(driver.stats().lost_samples, 0u);
}

TEST(PlateDriverFaults, ALostBatchIsAskedForAgainByItsSampleIndex) {
  TcpEmulator emu;
  int drops = 2;  // the batch, and its first re-send
  LinkLossProxy proxy(emu.address(), [&drops](const wpg::protocol::Frame& f, std::uint32_t) {
    const auto* batch = std::get_if<wpg::protocol::SampleBatch>(&f.message);
    return batch != nullptr && batch->first_index == 60 && drops-- > 0;
  });
  PlateDriver driver = PlateDriver::open(proxy.address(), kFast);
  expect_every_trial_as_the_mock(driver, 2);
  EXPECT_EQ(proxy.dropped(), 2);
  EXPECT_EQ(driver.stats().requested_samples, 60u);  // samples 60 to 89, twice
  EXPECT_EQ(driver.stats().lost_samples, 0u);
}

TEST(PlateDriverFaults, SamplesThatNeverComeAreACommunicationFaultAfterTheRetries) {
  TcpEmulator emu;
  LinkLossProxy proxy(emu.address(), [](const wpg::protocol::Frame& f, std::uint32_t) {
    const auto* batch = std::get_if<wpg::protocol::SampleBatch>(&f.message);
    return batch != nullptr && batch->first_index <= 100 && batch->first_index + batch->count > 100;
  });
  PlateDriver driver = PlateDriver::open(proxy.address(), kFast);
  wpg::StrokeRecord record;
  const auto o = run_trials(driver, 1, record)[0];
  ASSERT_FALSE(o.status.ok());
  EXPECT_EQ(o.status.fault().code, RigFaultCode::communication);
  EXPECT_TRUE(o.status.fault().recoverable);
  EXPECT_NE(o.status.fault().detail.find("30 of 200 samples lost on the link (5 rounds of Resend"),
            std::string::npos)
      << o.status.fault().detail;
  EXPECT_LT(o.seconds, kBound_s);
  EXPECT_EQ(proxy.dropped(), 1 + kFast.retries + 1);
}

TEST(PlateDriverFaults, DuplicatedFramesAreDroppedAndRecordsStayExact) {
  TcpEmulator emu(faulty({.duplicate_rate = 0.5}));
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::MockPlate reference({.seed = kSeed});
  wpg::StrokeRecord record, expected;
  const auto z = sine(driver.info(), 0.02, 0.2);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(driver.run(z, {.period_s = 0.2}, record).ok());
    ASSERT_TRUE(reference.run(z, {.period_s = 0.2}, expected).ok());
    expect_same_record(record, expected);
  }
  EXPECT_GT(driver.stats().duplicate_frames, 0u);
}

TEST(PlateDriverFaults, ADelayPastTheTimeoutIsARecoverableTimeout) {
  TcpEmulator emu(faulty({.delay_ms = 60}));
  wpg::PlateDriverParams p = kFast;
  p.retries = 1;
  PlateDriver driver = PlateDriver::open(emu.address(), p);
  wpg::StrokeRecord record;
  const auto outcomes = run_trials(driver, 1, record);
  ASSERT_FALSE(outcomes[0].status.ok());
  EXPECT_EQ(outcomes[0].status.fault().code, RigFaultCode::timeout);
  EXPECT_TRUE(outcomes[0].status.fault().recoverable);
  EXPECT_LT(outcomes[0].seconds, 0.5);  // 2 attempts of 20 ms, not the 60 ms delay per frame
}

TEST(PlateDriverFaults, ADisconnectMidTrialIsNonRecoverableAndRepeats) {
  TcpEmulator emu(faulty({.disconnect_after = 12}));  // hello, upload, start, then samples
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  const auto outcomes = run_trials(driver, 2, record);
  for (const auto& o : outcomes) {
    ASSERT_FALSE(o.status.ok());
    EXPECT_EQ(o.status.fault().code, RigFaultCode::communication);
    EXPECT_FALSE(o.status.fault().recoverable);
    EXPECT_LT(o.seconds, kBound_s);
  }
  // The emulator is back for the next connection, with a recoverable fault latched mid-run.
  PlateDriver again = PlateDriver::open(emu.address(), kFast);
  EXPECT_TRUE(run_trials(again, 1, record)[0].status.ok());
}

TEST(PlateDriverFaults, AStalledRigIsARecoverableTimeoutUntilTheHostReconnects) {
  TcpEmulator emu(faulty({.stall_after = 10}));
  wpg::StrokeRecord record;
  {
    PlateDriver driver = PlateDriver::open(emu.address(), kFast);
    const auto o = run_trials(driver, 1, record)[0];
    ASSERT_FALSE(o.status.ok());
    EXPECT_EQ(o.status.fault().code, RigFaultCode::timeout);
    EXPECT_TRUE(o.status.fault().recoverable);
    EXPECT_LT(o.seconds, kBound_s);
  }
  // The stall lasted until that host disconnected: the next connection is served, and its run
  // clears the communication fault the dropped run left latched.
  PlateDriver again = PlateDriver::open(emu.address(), kFast);
  const auto next = run_trials(again, 1, record)[0];
  EXPECT_TRUE(next.status.ok()) << next.status.fault().detail;
}

TEST(PlateDriverFaults, AnInjectedHardwareFaultIsLatchedUntilAPersonActs) {
  TcpEmulator emu(faulty({.fault_after = 9}));
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  for (const auto& o : run_trials(driver, 2, record)) {
    ASSERT_FALSE(o.status.ok());
    EXPECT_EQ(o.status.fault().code, RigFaultCode::hardware);
    EXPECT_FALSE(o.status.fault().recoverable);
    EXPECT_NE(o.status.fault().detail.find("fault_after = 9 frames"), std::string::npos);
  }
  const wpg::RigStatus cleared = driver.clear_fault();
  ASSERT_FALSE(cleared.ok());
  EXPECT_EQ(cleared.fault().code, RigFaultCode::hardware);
  EXPECT_TRUE(driver.stop().ok());  // stopping is always allowed
}

TEST(PlateDriverFaults, NanAndOutOfRangeSamplesAreARecoverableHardwareFault) {
  TcpEmulator emu(faulty({.nan_samples = 1.0}));
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  for (const auto& o : run_trials(driver, 4, record)) {
    ASSERT_FALSE(o.status.ok());
    EXPECT_EQ(o.status.fault().code, RigFaultCode::hardware);
    EXPECT_TRUE(o.status.fault().recoverable);
    EXPECT_NE(o.status.fault().detail.find("implausible sample"), std::string::npos);
  }
}

TEST(PlateDriverFaults, EmergencyStopLatchesUntilCleared) {
  TcpEmulator emu;
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  ASSERT_TRUE(driver.emergency_stop().ok());
  const auto o = run_trials(driver, 1, record)[0];
  ASSERT_FALSE(o.status.ok());
  EXPECT_EQ(o.status.fault().code, RigFaultCode::emergency_stop);
  EXPECT_FALSE(o.status.fault().recoverable);
  ASSERT_TRUE(driver.clear_fault().ok());
  EXPECT_TRUE(run_trials(driver, 1, record)[0].status.ok());
}

TEST(PlateDriverFaults, ADisconnectOnAPtyIsARecoverableTimeoutAndANewSessionWorks) {
  PtyEmulator emu(faulty({.disconnect_after = 12}));
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  const auto o = run_trials(driver, 1, record)[0];
  ASSERT_FALSE(o.status.ok());
  EXPECT_EQ(o.status.fault().code, RigFaultCode::timeout);
  EXPECT_TRUE(o.status.fault().recoverable);
  EXPECT_LT(o.seconds, kBound_s);
  PlateDriver again = PlateDriver::open(emu.address(), kFast);  // a new Hello
  const auto next = run_trials(again, 1, record)[0];
  EXPECT_TRUE(next.status.ok()) << next.status.fault().detail;
}

TEST(PlateDriver, ARunAllocatesNothingOnTheHostOnceTheRecordHasItsSize) {
  TcpEmulator emu;
  PlateDriver driver = PlateDriver::open(emu.address());
  const auto z = sine(driver.info(), 0.02, 1.0);
  wpg::StrokeRecord record;
  ASSERT_TRUE(driver.run(z, {.period_s = 1.0}, record).ok());
  const long before = wpg::testing::allocation_count();
  const bool ok = driver.run(z, {.period_s = 1.0}, record).ok() && driver.stop().ok();
  const long allocations = wpg::testing::allocation_count() - before;
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
}

TEST(PlateDriver, ALongRunIsAcknowledgedBeforeItIsPlayedAndFeedsTheWatchdog) {
  // 1.5 M samples (150 periods of 10 s, 149 of them settling: played, not streamed) take the
  // emulator far longer to play than the driver waits for the Ack of its Start (5 attempts of
  // 20 ms) or the rig's watchdog (40 ms). The rig acks before it plays, and reads the host's
  // heartbeats while it plays.
  TcpEmulator emu;
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::MockPlate reference({.seed = kSeed});
  const auto z = sine(driver.info(), 0.02, 10.0);
  const wpg::RunRequest request{.period_s = 10.0, .periods = 1, .settling_periods = 149};
  wpg::StrokeRecord record, expected;
  const wpg::RigStatus status = driver.run(z, request, record);
  ASSERT_TRUE(status.ok()) << status.fault().detail;
  ASSERT_TRUE(reference.run(z, request, expected).ok());
  expect_same_record(record, expected);
}

TEST(PlateDriver, RefusesABadRequestLocallyBeforeSendingOrAllocatingAnything) {
  TcpEmulator emu;
  // No heartbeat is due while the bad requests are refused: every frame sent would be an upload.
  PlateDriver driver =
      PlateDriver::open(emu.address(), {.heartbeat_period_ms = 10000, .watchdog_ms = 20000});
  wpg::MockPlate reference({.seed = kSeed});
  const auto z = sine(driver.info(), 0.02, 0.5);
  wpg::StrokeRecord record, expected;
  ASSERT_TRUE(driver.run(z, {.period_s = 0.5}, record).ok());
  ASSERT_TRUE(reference.run(z, {.period_s = 0.5}, expected).ok());
  const std::uint64_t sent = driver.stats().frames_sent;
  // 2e9 periods: the limit's InvalidArgument, not an allocation of 2e9 x 500 samples.
  expect_invalid_argument(
      [&] { (void)driver.run(z, {.period_s = 0.5, .periods = 2000000000}, record); },
      "request.periods + request.settling_periods must be <= limits.max_periods = 10000");
  expect_invalid_argument(
      [&] {
        (void)driver.run(z, {.period_s = 0.5, .periods = 9000, .settling_periods = 1001}, record);
      },
      "limits.max_periods");
  auto nan = z;
  nan[3] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid_argument([&] { (void)driver.run(nan, {.period_s = 0.5}, record); },
                          "setpoints[3] must be finite");
  expect_invalid_argument([&] { (void)driver.run(z, {.period_s = 0.25}, record); },
                          "setpoints length");
  // A cosine starts at +A, out of one sample's reach of the held heave (0 after a sine).
  std::vector<double> cosine;
  wpg::sample_trajectory([](double t) { return 0.02 * std::cos(2.0 * std::numbers::pi * t / 0.5); },
                         0.5, driver.info(), cosine);
  expect_invalid_argument([&] { (void)driver.run(cosine, {.period_s = 0.5}, record); }, "held z");
  EXPECT_EQ(driver.stats().frames_sent, sent);
  EXPECT_EQ(record.size(), 500);  // not resized
  // Nothing reached the rig: the next run matches a plate that never saw the bad ones.
  ASSERT_TRUE(driver.run(z, {.period_s = 0.5}, record).ok());
  ASSERT_TRUE(reference.run(z, {.period_s = 0.5}, expected).ok());
  expect_same_record(record, expected);
}

// ----- the rig side, seen through a bare protocol client -----

class RawClient {
 public:
  explicit RawClient(const std::string& address, std::uint16_t watchdog_ms = 200)
      : m_link(wpg::open_transport(address, std::chrono::milliseconds(1000))) {
    send(wpg::protocol::Hello{.watchdog_ms = watchdog_ms, .nonce = 5});
    const auto reply = wait_for<wpg::protocol::HelloReply>();
    info = reply.info;
  }
  std::uint32_t send(const wpg::protocol::Message& m) {
    m_link.send(m, ++m_seq, Clock::now() + std::chrono::seconds(1));
    return m_seq;
  }
  /// Sends `m` again with the last sequence number, as a retry does.
  void resend(const wpg::protocol::Message& m) {
    m_link.send(m, m_seq, Clock::now() + std::chrono::seconds(1));
  }
  /// The next message from the rig.
  wpg::protocol::Message next() {
    wpg::protocol::Frame f;
    if (m_link.receive(f, Clock::now() + std::chrono::seconds(1)) != wpg::IoStatus::ok)
      ADD_FAILURE() << "no message from the rig";
    return f.message;
  }
  template <class M>
  M wait_for(std::chrono::milliseconds timeout = std::chrono::milliseconds(1000)) {
    const auto deadline = Clock::now() + timeout;
    wpg::protocol::Frame f;
    while (m_link.receive(f, deadline) == wpg::IoStatus::ok) {
      if (const auto* m = std::get_if<M>(&f.message))
        return *m;
    }
    ADD_FAILURE() << "no message of the expected type";
    return {};
  }
  /// Uploads `z` in chunks; returns the reply to the last.
  void upload(const std::vector<double>& z, std::uint32_t crc) {
    send(wpg::protocol::TrajectoryBegin{.period_s = static_cast<double>(z.size()) / 1000.0,
                                        .samples = static_cast<std::uint32_t>(z.size()),
                                        .crc32 = crc});
    wait_for<wpg::protocol::Ack>();
    for (std::size_t at = 0; at < z.size(); at += wpg::protocol::kMaxChunkSamples) {
      wpg::protocol::TrajectoryChunk c;
      c.offset = static_cast<std::uint32_t>(at);
      c.count = static_cast<std::uint8_t>(std::min(wpg::protocol::kMaxChunkSamples, z.size() - at));
      std::copy_n(z.begin() + static_cast<std::ptrdiff_t>(at), c.count, c.setpoints_m.begin());
      send(c);
      wait_for<wpg::protocol::Ack>();
    }
  }
  wpg::RigInfo info;

 private:
  wpg::RigLink m_link;
  std::uint32_t m_seq = 0;
};

TEST(RigEmulator, NacksALimitViolationAndABadChecksumWithCodes) {
  TcpEmulator emu;
  RawClient client(emu.address());
  const auto high = sine(client.info, 0.06, 0.2);
  client.upload(high, wpg::protocol::crc32_of(high));
  const std::uint32_t seq = client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 1});
  const auto nack = client.wait_for<wpg::protocol::Nack>();
  EXPECT_EQ(nack.command_seq, seq);
  EXPECT_EQ(nack.code, wpg::protocol::NackCode::limit_violation);
  EXPECT_NE(nack.detail.view().find("max_abs_z_m"), std::string_view::npos);
  const auto z = sine(client.info, 0.02, 0.2);
  client.upload(z, wpg::protocol::crc32_of(z) ^ 1u);
  client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 1});
  EXPECT_EQ(client.wait_for<wpg::protocol::Nack>().code, wpg::protocol::NackCode::checksum);
  // The upload was consumed by the refused start: starting again needs a new upload.
  client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 1});
  EXPECT_EQ(client.wait_for<wpg::protocol::Nack>().code, wpg::protocol::NackCode::no_trajectory);
}

TEST(RigEmulator, RefusesOversizedUploadsWithoutAllocatingThem) {
  TcpEmulator emu;
  RawClient client(emu.address());
  client.send(wpg::protocol::TrajectoryBegin{.period_s = 1.0, .samples = 0xFFFFFFFFu, .crc32 = 0});
  EXPECT_EQ(client.wait_for<wpg::protocol::Nack>().code, wpg::protocol::NackCode::too_large);
}

TEST(RigEmulator, RepeatedCommandIsAnsweredAgainNotExecutedAgain) {
  TcpEmulator emu;
  RawClient client(emu.address());
  const auto z = sine(client.info, 0.02, 0.2);
  client.upload(z, wpg::protocol::crc32_of(z));
  // Send the same Start frame twice (a retry): two acks, one run.
  const wpg::protocol::Start start{.settling_periods = 0, .periods = 1};
  const std::uint32_t seq = client.send(start);
  client.resend(start);
  EXPECT_EQ(client.wait_for<wpg::protocol::Ack>().command_seq, seq);
  EXPECT_EQ(client.wait_for<wpg::protocol::Ack>().command_seq, seq);
  wpg::protocol::Status status;
  do {  // until the run has been streamed
    status = client.wait_for<wpg::protocol::Status>();
  } while (status.snapshot.state == wpg::protocol::RigState::running);
  EXPECT_EQ(status.snapshot.state, wpg::protocol::RigState::idle);
  emu.halt();
  EXPECT_NEAR(emu.plate().state().time_s, 0.2, 1e-12);
}

TEST(RigEmulator, ResendSendsTheAskedSamplesOfTheRunAgain) {
  TcpEmulator emu;
  RawClient client(emu.address());
  const auto z = sine(client.info, 0.02, 0.2);
  client.upload(z, wpg::protocol::crc32_of(z));
  const std::uint32_t run = client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 1});
  std::vector<wpg::protocol::Sample> streamed(z.size());
  for (bool ended = false; !ended;) {  // the stream, until the run's final Status
    const auto m = client.next();
    if (const auto* b = std::get_if<wpg::protocol::SampleBatch>(&m))
      std::copy_n(b->samples.begin(), b->count,
                  streamed.begin() + static_cast<std::ptrdiff_t>(b->first_index));
    if (const auto* s = std::get_if<wpg::protocol::Status>(&m))
      ended = s->run_seq == run && s->snapshot.state == wpg::protocol::RigState::idle;
  }
  // Another run's samples are not sent (the rig answers frames in order: the first batch after
  // both requests answers the second), and a request past the record is cut to it.
  client.send(wpg::protocol::Resend{.run_seq = run + 1, .first_index = 0, .count = 10});
  client.send(wpg::protocol::Resend{.run_seq = run, .first_index = 45, .count = 1000});
  for (std::uint32_t next = 45; next < z.size();) {
    const auto b = client.wait_for<wpg::protocol::SampleBatch>();
    ASSERT_EQ(b.run_seq, run);
    ASSERT_EQ(b.first_index, next);
    for (std::size_t k = 0; k < b.count; ++k) {
      EXPECT_EQ(b.samples[k].force_n, streamed[next + k].force_n);
      EXPECT_EQ(b.samples[k].z_measured_m, streamed[next + k].z_measured_m);
    }
    next += b.count;
  }
}

TEST(RigEmulator, ASecondClientIsToldBusyAndHungUpOn) {
  TcpEmulator emu;
  std::optional<PlateDriver> first = PlateDriver::open(emu.address(), kFast);
  const auto t0 = Clock::now();
  try {
    (void)PlateDriver::open(emu.address(), kFast);
    ADD_FAILURE() << "a second client was served";
  } catch (const wpg::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("refused the connection: busy (rig: serving another host"),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);  // not a timeout
  wpg::StrokeRecord record;
  EXPECT_TRUE(run_trials(*first, 1, record)[0].status.ok());  // the first was not disturbed
  first.reset();
  PlateDriver next = PlateDriver::open(emu.address(), kFast);  // served once the first has gone
  EXPECT_TRUE(run_trials(next, 1, record)[0].status.ok());
}

TEST(RigEmulator, AnIdleClientIsDisconnected) {
  TcpEmulator emu(faulty({.idle_timeout_ms = 100}));
  wpg::Transport idle = wpg::open_transport(emu.address(), std::chrono::seconds(1));
  const auto t0 = Clock::now();
  std::array<std::uint8_t, 4096> bytes;
  std::size_t got = 0;
  wpg::IoStatus s;
  do  // the rig's statuses, then the end of the connection
    s = idle.read_some(bytes, got, t0 + std::chrono::seconds(5));
  while (s == wpg::IoStatus::ok);
  EXPECT_EQ(s, wpg::IoStatus::closed);
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(waited, 0.09);
  EXPECT_LT(waited, 1.0);
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  EXPECT_TRUE(run_trials(driver, 1, record)[0].status.ok());
}

/// Seconds that halting `emu` takes.
double seconds_to_halt(TcpEmulator& emu) {
  const auto t0 = Clock::now();
  emu.halt();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(RigEmulator, StopsWithinASecondDuringALongDelay) {
  TcpEmulator emu(faulty({.delay_ms = 20000}));
  wpg::RigLink client(wpg::open_transport(emu.address(), std::chrono::seconds(1)));
  client.send(wpg::protocol::Hello{.nonce = 1}, 1, Clock::now() + std::chrono::seconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the reply waits 20 s
  EXPECT_LT(seconds_to_halt(emu), 1.0);
}

TEST(RigEmulator, StopsWithinASecondWhenTheClientNeverReads) {
  TcpEmulator emu;
  {
    RawClient client(emu.address(), 65535);  // the longest watchdog a Hello can ask for
    const auto z = sine(client.info, 0.02, 10.0);
    client.upload(z, wpg::protocol::crc32_of(z));
    // 1 M samples, 34 MB of batches: the socket's buffers (some 10 MB) fill within the second.
    client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 100});
    std::this_thread::sleep_for(std::chrono::seconds(1));
    EXPECT_LT(seconds_to_halt(emu), 1.0);
  }
}

TEST(RigEmulator, WatchdogStopsTheRunWhenTheHostGoesSilent) {
  TcpEmulator emu(faulty({.realtime = true}));
  {
    RawClient client(emu.address(), 30);
    const auto z = sine(client.info, 0.02, 0.5);
    client.upload(z, wpg::protocol::crc32_of(z));
    client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 2});  // a 1 s run
    const auto t0 = Clock::now();
    wpg::protocol::Status status;
    do {
      status = client.wait_for<wpg::protocol::Status>(std::chrono::milliseconds(500));
    } while (status.snapshot.state == wpg::protocol::RigState::running);
    const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_EQ(status.snapshot.state, wpg::protocol::RigState::fault);
    EXPECT_EQ(status.snapshot.fault_code, wpg::protocol::wire_code(RigFaultCode::communication));
    EXPECT_TRUE(status.snapshot.recoverable);
    EXPECT_NE(status.detail.view().find("watchdog"), std::string_view::npos);
    EXPECT_GE(waited, 0.025);
    EXPECT_LT(waited, 0.5);  // well before the 1 s run would have ended
  }
  // A driver clears the recoverable fault and runs afresh; its heartbeat keeps the watchdog fed.
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);
  wpg::StrokeRecord record;
  const auto o = run_trials(driver, 1, record)[0];
  EXPECT_TRUE(o.status.ok()) << o.status.fault().detail;
  EXPECT_GE(o.seconds, 0.2);  // real time
}

/// docs/protocol.md, section 3: a Status counts the samples its run has recorded so far, and a
/// latched fault holds the next trajectory's start at the park, z = 0 (Snapshot.held_z_m). The
/// same test on both ends: the emulator here, the firmware in QEMU below.
void expect_progress_and_park_at_zero(RawClient& client) {
  const auto z = sine(client.info, 0.02, 0.5);
  client.upload(z, wpg::protocol::crc32_of(z));
  const std::uint32_t run = client.send(wpg::protocol::Start{.settling_periods = 1, .periods = 2});
  std::uint32_t last = 0;
  bool partway = false;
  for (;;) {
    const auto s = client.wait_for<wpg::protocol::Status>();
    if (::testing::Test::HasFailure())
      return;
    if (s.run_seq != run)
      continue;
    EXPECT_GE(s.recorded_samples, last);
    last = s.recorded_samples;
    if (s.snapshot.state != wpg::protocol::RigState::running) {
      EXPECT_EQ(s.snapshot.state, wpg::protocol::RigState::idle);
      EXPECT_EQ(last, 1000u);  // the 2 recorded periods, not the settling one
      break;
    }
    partway = partway || (last > 0 && last < 1000);
  }
  EXPECT_TRUE(partway) << "no Status of the run counted part of it";
  client.upload(z, wpg::protocol::crc32_of(z));
  client.send(wpg::protocol::Start{.settling_periods = 0, .periods = 2});
  const auto batch = client.wait_for<wpg::protocol::SampleBatch>();
  EXPECT_NE(batch.samples[batch.count - 1].z_command_m, 0.0);  // under way
  client.send(wpg::protocol::EmergencyStop{});
  const auto ack = client.wait_for<wpg::protocol::Ack>();
  EXPECT_EQ(ack.snapshot.state, wpg::protocol::RigState::fault);
  EXPECT_EQ(ack.snapshot.held_z_m, 0.0);
}

TEST(RigEmulator, AStatusCountsTheSamplesRecordedSoFarAndAFaultParksTheNextStartAtZero) {
  TcpEmulator emu(faulty({.realtime = true}));
  RawClient client(emu.address(), 10000);
  expect_progress_and_park_at_zero(client);
}

// ----- addresses and listeners -----

TEST(RigAddress, ParsesTcpAndSerialAndRejectsTheRestWithTheAcceptedForms) {
  const auto tcp = wpg::parse_rig_address("tcp://localhost:5555");
  EXPECT_EQ(tcp.kind, wpg::RigAddress::Kind::tcp);
  EXPECT_EQ(tcp.host_or_path, "localhost");
  EXPECT_EQ(tcp.port, 5555);
  const auto serial = wpg::parse_rig_address("serial:/dev/ttyUSB0@921600");
  EXPECT_EQ(serial.kind, wpg::RigAddress::Kind::serial);
  EXPECT_EQ(serial.host_or_path, "/dev/ttyUSB0");
  EXPECT_EQ(serial.baud, 921600);
  EXPECT_EQ(wpg::parse_rig_address("serial:/dev/pts/3").baud, 115200);
  const auto ipv6 = wpg::parse_rig_address("tcp://[::1]:5555");  // the brackets are not the host
  EXPECT_EQ(ipv6.kind, wpg::RigAddress::Kind::tcp);
  EXPECT_EQ(ipv6.host_or_path, "::1");
  EXPECT_EQ(ipv6.port, 5555);
  EXPECT_EQ(wpg::parse_rig_address("tcp://[fe80::1%eth0]:0").host_or_path, "fe80::1%eth0");
  for (const char* bad :
       {"udp://x:1", "tcp://host", "tcp://:80", "tcp://h:99999", "serial:", "serial:/dev/x@fast",
        "tcp://::1:80", "tcp://[::1]", "tcp://[]:80", "tcp://[::1:80", "tcp://[::1]80"}) {
    try {
      (void)wpg::parse_rig_address(bad);
      ADD_FAILURE() << bad;
    } catch (const wpg::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("tcp://HOST:PORT or serial:PATH[@BAUD]"),
                std::string::npos);
    }
  }
  EXPECT_THROW(wpg::open_serial("/dev/null", 12345), wpg::InvalidArgument);
  EXPECT_THROW(wpg::open_serial("/nonexistent/tty"), wpg::IoError);
}

TEST(TcpListener, BindsLoopbackByDefault) {
  wpg::TcpListener listener;
  EXPECT_EQ(listener.address().rfind("tcp://127.0.0.1:", 0), 0u);
  EXPECT_TRUE(listener.loopback());
  EXPECT_TRUE(wpg::TcpListener(0, "localhost").loopback());
  EXPECT_FALSE(wpg::TcpListener(0, "0.0.0.0").loopback());  // every interface
  EXPECT_GT(listener.port(), 0);
  // Nobody there: accept() gives up at its deadline, connect fails with the address named.
  EXPECT_FALSE(listener.accept(Clock::now() + std::chrono::milliseconds(5)).is_open());
  try {
    (void)PlateDriver::open("tcp://127.0.0.1:1", {.connect_timeout_ms = 100});
    ADD_FAILURE() << "connected to port 1";
  } catch (const wpg::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("tcp://127.0.0.1:1"), std::string::npos);
  }
}

/// A rig on its own thread that answers the first Hello on `listener` with `reply` (its nonce
/// echoed), then hangs up.
std::thread answer_hello(wpg::TcpListener& listener, wpg::protocol::HelloReply reply) {
  return std::thread([&listener, reply]() mutable {
    wpg::RigLink link(listener.accept(Clock::now() + std::chrono::seconds(2)));
    wpg::protocol::Frame f;
    const auto deadline = Clock::now() + std::chrono::seconds(2);
    while (link.receive(f, deadline) == wpg::IoStatus::ok) {
      if (const auto* hello = std::get_if<wpg::protocol::Hello>(&f.message)) {
        reply.nonce = hello->nonce;
        link.send(reply, 1, deadline);
        break;
      }
    }
  });
}

TEST(PlateDriver, RefusesARigOfAnotherProtocolVersion) {
  // Version 1 rigs ack a Start only once they have played it, and know no Resend.
  wpg::TcpListener listener;
  std::thread rig = answer_hello(listener, {.version = 1});
  try {
    (void)PlateDriver::open(listener.address());
    ADD_FAILURE() << "accepted version 1";
  } catch (const wpg::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("protocol version 1, this driver version 2"),
              std::string::npos)
        << e.what();
  }
  rig.join();
}

TEST(RigInfo, ValidateNamesTheFirstBadField) {
  EXPECT_NO_THROW(wpg::RigInfo{}.validate());
  expect_invalid_argument([] { wpg::RigInfo{.sample_rate_hz = 0.0}.validate(); },
                          "RigInfo: sample_rate_hz must be finite and > 0 (got 0)");
  expect_invalid_argument([] { wpg::RigInfo{.plate_mass_kg = -0.5}.validate(); },
                          "RigInfo: plate_mass_kg must be finite and > 0 (got -0.5)");
  expect_invalid_argument(
      [] { wpg::RigInfo{.lever_radius_m = std::numeric_limits<double>::infinity()}.validate(); },
      "RigInfo: lever_radius_m must be finite and > 0");
  expect_invalid_argument([] { wpg::RigInfo{.limits = {.max_periods = 0}}.validate(); },
                          "RigLimits: max_periods must be >= 1 (got 0)");
}

TEST(PlateDriver, RefusesARigThatReportsInvalidInformation) {
  struct Case {
    wpg::protocol::HelloReply reply;
    const char* field;
  };
  const Case cases[] = {
      {{.info = {.plate_mass_kg = 0.0}}, "RigInfo: plate_mass_kg must be finite and > 0 (got 0)"},
      {{.info = {.lever_radius_m = std::numeric_limits<double>::quiet_NaN()}}, "lever_radius_m"},
      {{.info = {.sample_rate_hz = -1000.0}}, "sample_rate_hz"},
      {{.info = {.limits = {.min_period_s = 2.0, .max_period_s = 1.0}}}, "max_period_s"},
      {{.max_trajectory_samples = 0}, "HelloReply: max_trajectory_samples must be >= 1 (got 0)"},
  };
  for (const Case& c : cases) {
    wpg::TcpListener listener;
    std::thread rig = answer_hello(listener, c.reply);
    try {
      (void)PlateDriver::open(listener.address());
      ADD_FAILURE() << "accepted a rig reporting " << c.field;
    } catch (const wpg::IoError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("rig at tcp://127.0.0.1:"), std::string::npos) << what;
      EXPECT_NE(what.find("reported invalid information"), std::string::npos) << what;
      EXPECT_NE(what.find(c.field), std::string::npos) << what;
    }
    rig.join();
  }
}

TEST(PlateDriver, ASilentPeerFailsTheHandshakeWithinItsTimeout) {
  wpg::TcpListener listener;  // accepts into its backlog but never answers
  const auto t0 = Clock::now();
  EXPECT_THROW((void)PlateDriver::open(listener.address(),
                                       {.connect_timeout_ms = 60, .reply_timeout_ms = 20}),
               wpg::IoError);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 0.5);
}

// ----- learning through the driver -----

using Optimizer = wpg::ShellWeightPerturbation<5>;
Optimizer make_conformance_optimizer() {
  const auto w0 = wpg::SymmetricStroke::square();
  return Optimizer(w0, wpg::ShellSampler<5>(0.04 * w0.norm()),
                   {.learning_rate = 0.5, .goal = wpg::Goal::maximize, .fixed_norm = w0.norm()});
}
const wpg::SymmetricStroke kConformanceStroke({.amplitude_m = 0.03, .period_s = 1.0});

template <class Rig>
wpg::RunSummary learn(Rig& rig, const fs::path& log, std::uint64_t trials, bool resume = false) {
  wpg::Learner learner(rig, kConformanceStroke, make_conformance_optimizer(),
                       {.trials = trials, .seed = kSeed});
  learner.set_log(log);
  learner.set_checkpoint(fs::path(log) += ".ckpt");
  if (resume)
    learner.resume();
  return learner.run();
}

TEST(PlateDriverLearning, SameSeedSameTrialLogAsTheInProcessMock) {
  TempDir dir;
  for (const double fault_probability : {0.0, 0.3}) {
    const wpg::MockPlateParams plate{.seed = kSeed, .fault_probability = fault_probability};
    wpg::MockPlate mock(plate);
    const auto mock_log = dir.path / ("mock" + std::to_string(fault_probability) + ".csv");
    const auto a = learn(mock, mock_log, 25);
    TcpEmulator emu({.plate = plate});
    PlateDriver driver = PlateDriver::open(emu.address());
    const auto driver_log = dir.path / ("driver" + std::to_string(fault_probability) + ".csv");
    const auto b = learn(driver, driver_log, 25);
    EXPECT_EQ(a.ok, b.ok);
    EXPECT_EQ(a.faults, b.faults);
    EXPECT_EQ(read(mock_log), read(driver_log));
    if (fault_probability > 0.0) {
      EXPECT_GT(b.faults, 0u);  // the faults travelled too, with their text
    }
  }
}

TEST(PlateDriverLearning, ADisconnectLeavesLogAndCheckpointConsistentAndResumeCompletes) {
  TempDir dir;
  const auto log = dir.path / "log.csv";
  TcpEmulator emu(faulty({.disconnect_after = 150}));  // in the third trial
  {
    PlateDriver driver = PlateDriver::open(emu.address(), kFast);
    const auto summary = learn(driver, log, 8);
    EXPECT_EQ(summary.reason, wpg::StopReason::rig_fault);
    ASSERT_TRUE(summary.fault.has_value());
    EXPECT_FALSE(summary.fault->recoverable);
    EXPECT_LT(summary.trials, 8u);
  }
  std::istringstream rows(read(log));
  std::vector<std::string> lines;
  for (std::string line; std::getline(rows, line);)
    lines.push_back(line);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_NE(lines.back().find("rig_fault"), std::string::npos);
  PlateDriver driver = PlateDriver::open(emu.address(), kFast);  // the rig is back
  const auto summary = learn(driver, log, 8, true);
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_EQ(summary.trials, 8u);
  std::istringstream all(read(log));
  int count = 0;
  for (std::string line; std::getline(all, line);)
    ++count;
  EXPECT_EQ(count, 9);  // header and 8 rows
}

}  // namespace

namespace wpg {
// Names the injection in test output instead of a byte dump.
void PrintTo(const RigEmulatorParams& p, std::ostream* os) {
  *os << "drop " << p.drop_rate << " corrupt " << p.corrupt_rate << " duplicate "
      << p.duplicate_rate << " delay_ms " << p.delay_ms << " disconnect_after "
      << p.disconnect_after << " stall_after " << p.stall_after << " fault_after " << p.fault_after
      << " nan " << p.nan_samples;
}
}  // namespace wpg

namespace {

std::size_t log_rows(const fs::path& log) {
  std::istringstream text(read(log));
  std::size_t rows = 0;
  for (std::string line; std::getline(text, line);)
    ++rows;
  return rows - 1;  // the header
}

/// Every fault scenario under the learner: the run ends (or completes) with a log row per
/// checkpointed trial, and the run resumes to completion on a healthy rig.
class LearnerUnderFaults : public ::testing::TestWithParam<RigEmulatorParams> {};

TEST_P(LearnerUnderFaults, LogAndCheckpointStayConsistentAndResumeCompletes) {
  TempDir dir;
  const auto log = dir.path / "log.csv";
  {
    TcpEmulator emu(faulty(GetParam()));
    PlateDriver driver = PlateDriver::open(emu.address(), kFast);
    const auto summary = learn(driver, log, 6);
    EXPECT_EQ(log_rows(log), summary.trials);
    if (summary.reason == wpg::StopReason::rig_fault) {
      ASSERT_TRUE(summary.fault.has_value());
    }
  }
  TcpEmulator healthy;
  PlateDriver driver = PlateDriver::open(healthy.address(), kFast);
  const auto summary = learn(driver, log, 6, true);
  EXPECT_EQ(summary.reason, wpg::StopReason::completed);
  EXPECT_EQ(summary.trials, 6u);
  EXPECT_EQ(log_rows(log), 6u);
}

std::string fault_name(const ::testing::TestParamInfo<RigEmulatorParams>& param) {
  static const char* const kNames[] = {"corrupt",    "drop",  "duplicate", "delay",
                                       "disconnect", "stall", "fault",     "nan_samples"};
  return kNames[param.index];
}

INSTANTIATE_TEST_SUITE_P(
    Faults, LearnerUnderFaults,
    ::testing::Values(RigEmulatorParams{.corrupt_rate = 0.02}, RigEmulatorParams{.drop_rate = 0.02},
                      RigEmulatorParams{.duplicate_rate = 0.5}, RigEmulatorParams{.delay_ms = 25},
                      RigEmulatorParams{.disconnect_after = 150},
                      RigEmulatorParams{.stall_after = 100}, RigEmulatorParams{.fault_after = 100},
                      RigEmulatorParams{.nan_samples = 0.3}),
    fault_name);

// ----- the firmware in QEMU (docs/firmware.md) -----
//
// The rig's side written for a microcontroller from docs/protocol.md alone, run in
// qemu-system-arm. The conformance suite above runs on it (PlateDriverFirmware); these are its
// own scenarios. Each boots a fresh firmware; QEMU is killed at the end of the test.

using wpg::testing::QemuFirmware;
namespace proto = wpg::protocol;

/// The firmware plays in real time, and a RawClient sends no heartbeat: a watchdog that outlasts
/// the tests' runs.
constexpr std::uint16_t kLongWatchdogMs = 10000;

/// The run `run`'s messages until its final Status: its batches must come in order, whole and
/// each sample once. Returns the final Status, and the samples in `streamed`.
proto::Status stream_of_run(RawClient& client, std::uint32_t run,
                            std::vector<proto::Sample>& streamed) {
  streamed.clear();
  for (;;) {
    const auto m = client.next();
    if (const auto* b = std::get_if<proto::SampleBatch>(&m)) {
      EXPECT_EQ(b->run_seq, run);
      EXPECT_EQ(b->first_index, streamed.size()) << "a gap or a repeat in the sample indices";
      streamed.insert(streamed.end(), b->samples.begin(), b->samples.begin() + b->count);
    }
    if (const auto* s = std::get_if<proto::Status>(&m)) {
      if (s->run_seq == run && s->snapshot.state != proto::RigState::running)
        return *s;
    }
    if (::testing::Test::HasFailure())  // no message within a second
      return {};
  }
}

TEST(Firmware, EveryRunStreamsWholeContiguousPeriodsWithoutGapsOrRepeats) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  RawClient client(fw.address(), kLongWatchdogMs);
  std::vector<proto::Sample> streamed;
  for (int trial = 0; trial < 20; ++trial) {
    const int periods = 1 + trial % 2, settling = trial % 3 == 0 ? 1 : 0;
    const auto z = sine(client.info, 0.01 + 0.0005 * trial, 0.2);
    client.upload(z, proto::crc32_of(z));
    const std::uint32_t run =
        client.send(proto::Start{.settling_periods = settling, .periods = periods});
    const proto::Status end = stream_of_run(client, run, streamed);
    ASSERT_EQ(end.snapshot.state, proto::RigState::idle) << trial << ": " << end.detail.view();
    ASSERT_EQ(streamed.size(), z.size() * static_cast<std::size_t>(periods)) << trial;
    EXPECT_EQ(end.recorded_samples, streamed.size());
    for (std::size_t i = 0; i < streamed.size(); ++i)  // whole periods from the period's start
      ASSERT_EQ(streamed[i].z_command_m, z[i % z.size()]) << trial << ", sample " << i;
  }
}

TEST(Firmware, TheWatchdogStopsTheMotionWithinItsTimeWhenTheHostGoesSilent) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  {
    RawClient client(fw.address(), 30);
    const auto z = sine(client.info, 0.02, 0.5);
    client.upload(z, proto::crc32_of(z));
    const std::uint32_t run = client.send(proto::Start{.settling_periods = 0, .periods = 2});
    const auto t0 = Clock::now();  // a 1 s run, and from now on silence
    proto::Status status;
    do {
      status = client.wait_for<proto::Status>(std::chrono::milliseconds(500));
    } while (!::testing::Test::HasFailure() &&
             (status.run_seq != run || status.snapshot.state == proto::RigState::running));
    const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
    EXPECT_EQ(status.snapshot.state, proto::RigState::fault);
    EXPECT_EQ(status.snapshot.fault_code, proto::wire_code(RigFaultCode::communication));
    EXPECT_TRUE(status.snapshot.recoverable);
    EXPECT_NE(status.detail.view().find("watchdog"), std::string_view::npos);
    EXPECT_GE(waited, 0.025);
    EXPECT_LT(waited, 0.5);  // 30 ms and a status period, well before the run's end
    // The motion stopped at the trip: no sample is recorded after it.
    EXPECT_LT(status.recorded_samples, 500u);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(client.wait_for<proto::Status>().recorded_samples, status.recorded_samples);
  }
  // A driver clears the recoverable fault and runs afresh; its heartbeat feeds the watchdog.
  PlateDriver driver = PlateDriver::open(fw.address(), kQemuDriver);
  wpg::StrokeRecord record;
  const auto o = run_trials(driver, 1, record)[0];
  EXPECT_TRUE(o.status.ok()) << o.status.fault().detail;
}

TEST(Firmware, ACorruptUploadIsRefusedByItsCrcAndConsumed) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  RawClient client(fw.address(), kLongWatchdogMs);
  const auto z = sine(client.info, 0.02, 0.2);
  const std::uint32_t crc = proto::crc32_of(z);
  auto corrupt = z;  // one bit of one setpoint flipped on the way, under the true CRC
  corrupt[57] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(corrupt[57]) ^ 1u);
  const proto::Start start{.settling_periods = 0, .periods = 1};
  client.upload(corrupt, crc);
  client.send(start);
  EXPECT_EQ(client.wait_for<proto::Nack>().code, proto::NackCode::checksum);
  client.send(start);  // the refused upload was consumed
  EXPECT_EQ(client.wait_for<proto::Nack>().code, proto::NackCode::no_trajectory);
  client.upload(z, crc ^ 0x80000000u);  // the CRC corrupted instead
  client.send(start);
  EXPECT_EQ(client.wait_for<proto::Nack>().code, proto::NackCode::checksum);
  client.upload(z, crc);
  const std::uint32_t run = client.send(start);
  EXPECT_EQ(client.wait_for<proto::Ack>().command_seq, run);
  std::vector<proto::Sample> streamed;
  EXPECT_EQ(stream_of_run(client, run, streamed).snapshot.state, proto::RigState::idle);
}

TEST(Firmware, AnEmergencyStopMidRunLatchesUntilClearedAndTheRigRunsAgain) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  {
    RawClient client(fw.address(), kLongWatchdogMs);
    const auto z = sine(client.info, 0.02, 0.5);
    client.upload(z, proto::crc32_of(z));
    client.send(proto::Start{.settling_periods = 0, .periods = 2});
    (void)client.wait_for<proto::SampleBatch>();  // running
    client.send(proto::EmergencyStop{});
    (void)client.wait_for<proto::Ack>();
    const auto status = client.wait_for<proto::Status>();
    EXPECT_EQ(status.snapshot.state, proto::RigState::fault);
    EXPECT_EQ(status.snapshot.fault_code, proto::wire_code(RigFaultCode::emergency_stop));
    EXPECT_FALSE(status.snapshot.recoverable);
    EXPECT_EQ(status.snapshot.held_z_m, 0.0);  // the next trajectory starts at the park, 0
    EXPECT_LT(status.recorded_samples, 1000u);
    // Latched: a new upload is refused with the fault's text, a Stop leaves it latched.
    client.send(proto::TrajectoryBegin{.period_s = 0.5, .samples = 500, .crc32 = 0});
    const auto refused = client.wait_for<proto::Nack>();
    EXPECT_EQ(refused.code, proto::NackCode::fault_latched);
    EXPECT_NE(refused.detail.view().find("emergency stop"), std::string_view::npos);
    client.send(proto::Stop{});
    EXPECT_EQ(client.wait_for<proto::Ack>().snapshot.state, proto::RigState::fault);
  }
  // Through the driver: a run reports the latched stop, clear_fault() releases it.
  PlateDriver driver = PlateDriver::open(fw.address(), kQemuDriver);
  wpg::StrokeRecord record;
  const auto o = run_trials(driver, 1, record)[0];
  ASSERT_FALSE(o.status.ok());
  EXPECT_EQ(o.status.fault().code, RigFaultCode::emergency_stop);
  ASSERT_TRUE(driver.clear_fault().ok());
  EXPECT_TRUE(run_trials(driver, 1, record)[0].status.ok());
  ASSERT_TRUE(driver.emergency_stop().ok());  // and once more, idle, through the driver
  EXPECT_EQ(run_trials(driver, 1, record)[0].status.fault().code, RigFaultCode::emergency_stop);
  ASSERT_TRUE(driver.clear_fault().ok());
  EXPECT_TRUE(run_trials(driver, 1, record)[0].status.ok());
}

// docs/protocol.md, section 4, "Start": the checks a rig applies, spelled out. Both ends decide
// the edges alike: |z| up to fl(max_abs_z_m + 8 eps max_abs_z_m), a period within 1e-9 of a
// whole number of samples.
TEST(Firmware, DecidesTheEdgesOfItsLimitsAsTheHostDoes) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  RawClient client(fw.address(), kLongWatchdogMs);
  const auto accepted_by_firmware = [&](const std::vector<double>& z, double period_s) {
    client.send(proto::TrajectoryBegin{.period_s = period_s,
                                       .samples = static_cast<std::uint32_t>(z.size()),
                                       .crc32 = proto::crc32_of(z)});
    (void)client.wait_for<proto::Ack>();
    for (std::size_t at = 0; at < z.size(); at += proto::kMaxChunkSamples) {
      proto::TrajectoryChunk c{
          .offset = static_cast<std::uint32_t>(at),
          .count = static_cast<std::uint8_t>(std::min(proto::kMaxChunkSamples, z.size() - at))};
      std::copy_n(z.begin() + static_cast<std::ptrdiff_t>(at), c.count, c.setpoints_m.begin());
      client.send(c);
      (void)client.wait_for<proto::Ack>();
    }
    const std::uint32_t run = client.send(proto::Start{.settling_periods = 0, .periods = 1});
    for (;;) {
      const auto m = client.next();
      if (const auto* n = std::get_if<proto::Nack>(&m)) {
        EXPECT_EQ(n->code, proto::NackCode::limit_violation) << n->detail.view();
        return false;
      }
      if (const auto* a = std::get_if<proto::Ack>(&m); a != nullptr && a->command_seq == run) {
        std::vector<proto::Sample> streamed;
        (void)stream_of_run(client, run, streamed);
        return true;
      }
      if (::testing::Test::HasFailure())
        return false;
    }
  };
  const auto accepted_by_host = [&](const std::vector<double>& z, double period_s) {
    try {
      wpg::check_trajectory(client.info, z, {.period_s = period_s}, 0.0);
      return true;
    } catch (const wpg::InvalidArgument&) {
      return false;
    }
  };
  auto z = sine(client.info, 0.05, 0.5);
  ASSERT_EQ(z[125], 0.05);  // the peak, at the limit
  std::vector<bool> verdicts;
  for (int ulps = 12; ulps <= 14; ++ulps) {
    double peak = 0.05;
    for (int k = 0; k < ulps; ++k)
      peak = std::nextafter(peak, 1.0);
    z[125] = peak;
    const bool host = accepted_by_host(z, 0.5);
    EXPECT_EQ(accepted_by_firmware(z, 0.5), host) << ulps << " ulps above max_abs_z_m";
    verdicts.push_back(host);
  }
  EXPECT_EQ(verdicts, (std::vector<bool>{true, true, false}));  // 13 ulps in, 14 out
  z[125] = 0.05;
  for (const double relative : {4e-10, 4e-9}) {  // 500.0000002 samples is 500, 500.000002 is not
    const double period_s = 0.5 * (1.0 + relative);
    const bool host = accepted_by_host(z, period_s);
    EXPECT_EQ(accepted_by_firmware(z, period_s), host) << relative;
    EXPECT_EQ(host, relative < 1e-9);
  }
}

// docs/protocol.md, section 4, "Resend": a rig with little memory keeps its latest samples only.
TEST(Firmware, ResendsTheSamplesItStillHoldsAndNoOlderOnes) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  RawClient client(fw.address(), kLongWatchdogMs);
  const auto z = sine(client.info, 0.02, 0.5);
  client.upload(z, proto::crc32_of(z));
  const std::uint32_t run = client.send(proto::Start{.settling_periods = 0, .periods = 2});
  std::vector<proto::Sample> streamed;
  ASSERT_EQ(stream_of_run(client, run, streamed).snapshot.state, proto::RigState::idle);
  ASSERT_EQ(streamed.size(), 1000u);
  // The firmware holds the last 512: samples 0..487 are gone, so the first request sends
  // nothing and the first batch to come answers the second.
  client.send(proto::Resend{.run_seq = run, .first_index = 0, .count = 10});
  client.send(proto::Resend{.run_seq = run, .first_index = 980, .count = 20});
  const auto b = client.wait_for<proto::SampleBatch>();
  ASSERT_EQ(b.first_index, 980u);
  ASSERT_EQ(b.count, 20u);
  for (std::size_t k = 0; k < b.count; ++k)
    EXPECT_EQ(b.samples[k].force_n, streamed[980 + k].force_n);
}

TEST(Firmware, AStatusCountsTheSamplesRecordedSoFarAndAFaultParksTheNextStartAtZero) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw;
  RawClient client(fw.address(), kLongWatchdogMs);
  expect_progress_and_park_at_zero(client);
}

// Its footprint at run time (docs/performance.md, "Rig firmware"), from the console's telemetry.
TEST(Firmware, ItsLoopKeepsItsDeadlineAndItsStackStaysInItsRegion) {
  if (!QemuFirmware::available())
    GTEST_SKIP() << kNoFirmware;
  QemuFirmware fw(QemuFirmware::Clock::instructions);
  PlateDriver driver = PlateDriver::open(fw.address(), kQemuDriver);
  wpg::StrokeRecord record;
  for (const auto& o : run_trials(driver, 3, record))
    EXPECT_TRUE(o.status.ok()) << o.status.fault().detail;
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // the next telemetry line
  const long long stack = fw.telemetry("stack_peak_bytes");
  const long long cycles = fw.telemetry("max_tick_cycles");
  EXPECT_GT(stack, 0);
  EXPECT_LT(stack, fw.telemetry("stack_bytes"));
  EXPECT_GT(cycles, 0);
  EXPECT_LT(cycles, 50000);  // a tick's 1 ms at 50 MHz
  EXPECT_EQ(fw.telemetry("bad_frames"), 0);
  EXPECT_EQ(fw.telemetry("rx_overflows"), 0);
  ::testing::Test::RecordProperty("stack_peak_bytes", std::to_string(stack));
  ::testing::Test::RecordProperty("max_tick_cycles", std::to_string(cycles));
  std::cout << "firmware: stack peak " << stack << " B, longest tick " << cycles
            << " SysTick counts, " << fw.telemetry("overruns") << " late ticks\n";
}

}  // namespace
