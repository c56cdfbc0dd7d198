// Hostile rigs over loopback: a fake rig on its own thread floods the driver with frames it
// discards, falls silent, claims a sample rate that would make the host allocate gigabytes,
// speaks another protocol version, sends torn frames, hangs up in the middle of a reply, or
// trickles its bytes. Every case must end with the typed error docs/protocol.md ("Fault matrix")
// documents, within its deadline plus 1 s. The deadlines are kept short (kParams) so that the
// suite takes a few seconds; a hostile rig streams for at most kStreamFor, so that a driver that
// lets the stream hold it shows as a case far over its deadline rather than as a hang.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <sys/socket.h>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include <wpg/driver.hpp>

namespace test_hostile_rig {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace p = wpg::protocol;

/// Short deadlines: the hello gives up after 200 ms, a command after 2 attempts of 50 ms.
constexpr wpg::PlateDriverParams kParams{.connect_timeout_ms = 200,
                                         .reply_timeout_ms = 50,
                                         .retries = 1,
                                         .silence_timeout_ms = 200,
                                         .heartbeat_period_ms = 20,
                                         .watchdog_ms = 200};
/// The documented deadline of the hello [s].
constexpr double kHelloDeadline = kParams.connect_timeout_ms / 1000.0;
/// The documented deadline of stop(): its drain (at most one reply timeout), then every attempt.
constexpr double kCommandDeadline = (kParams.retries + 2) * kParams.reply_timeout_ms / 1000.0;
/// How long a hostile rig keeps streaming at most: far beyond every deadline above.
constexpr auto kStreamFor = 5s;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A fake rig on a loopback port: it accepts one driver and runs `act` on that link on its own
/// thread, with a time limit; the link closes when `act` returns.
class FakeRig {
 public:
  using Act = std::function<void(wpg::RigLink&, Clock::time_point until)>;
  explicit FakeRig(Act act)
      : m_thread([this, act = std::move(act)] {
          wpg::RigLink link(m_listener.accept(Clock::now() + kStreamFor));
          if (!link.transport().is_open())
            return;
          // A deep send buffer keeps a flood ahead of the driver even when this thread waits for
          // a core.
          const int bytes = 8 << 20;
          ::setsockopt(link.transport().fd(), SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
          act(link, Clock::now() + kStreamFor);
        }) {}
  FakeRig(const FakeRig&) = delete;
  FakeRig& operator=(const FakeRig&) = delete;
  ~FakeRig() { m_thread.join(); }
  std::string address() const { return m_listener.address(); }

 private:
  wpg::TcpListener m_listener;  // before the thread, which uses it
  std::thread m_thread;
};

/// Waits for the driver's Hello and returns its nonce, or nullopt if none came by `until`.
std::optional<std::uint32_t> await_hello(wpg::RigLink& link, Clock::time_point until) {
  p::Frame f;
  while (link.receive(f, until) == wpg::IoStatus::ok)
    if (const auto* hello = std::get_if<p::Hello>(&f.message))
      return hello->nonce;
  return std::nullopt;
}

/// Answers the driver's Hello with `reply` (its nonce echoed), as frame 1.
bool answer_hello(wpg::RigLink& link, Clock::time_point until, p::HelloReply reply = {}) {
  const auto nonce = await_hello(link, until);
  if (!nonce)
    return false;
  reply.nonce = *nonce;
  return link.send(reply, 1, until) == wpg::IoStatus::ok;
}

/// Reads and ignores whatever the driver sends, until it hangs up or `until`.
void await_hangup(wpg::RigLink& link, Clock::time_point until) {
  p::Frame f;
  while (Clock::now() < until && link.receive(f, until) != wpg::IoStatus::closed) {
  }
}

/// The wire bytes of `message` as frame `seq`.
std::vector<std::uint8_t> frame_bytes(wpg::RigLink& link, const p::Message& message,
                                      std::uint32_t seq) {
  const auto bytes = link.encode(message, seq);
  return {bytes.begin(), bytes.end()};
}

/// What a flood repeats.
enum class Flood {
  new_frames,   ///< frames the driver has not seen, numbered on from 2
  same_frames,  ///< frame 2, again and again
  torn_frames,  ///< the first half of frame 2 and a delimiter, again and again
};

/// 64 KiB of frames of `message` as `kind` says, numbered from `seq` on for new frames (`seq`
/// ends past the last).
std::vector<std::uint8_t> chunk_of(wpg::RigLink& link, const p::Message& message, Flood kind,
                                   std::uint32_t& seq) {
  std::vector<std::uint8_t> chunk;
  while (chunk.size() < 65536) {
    const auto bytes = link.encode(message, kind == Flood::new_frames ? seq++ : seq);
    const auto used = kind == Flood::torn_frames ? bytes.first(bytes.size() / 2) : bytes;
    chunk.insert(chunk.end(), used.begin(), used.end());
    if (kind == Flood::torn_frames)
      chunk.push_back(0x00);
  }
  return chunk;
}

/// Writes 64 KiB chunks of `message` (as `kind` says) faster than the driver reads them, until
/// `until` or the driver hangs up.
void flood(wpg::RigLink& link, Clock::time_point until, const p::Message& message, Flood kind) {
  std::uint32_t seq = 2;
  std::vector<std::uint8_t> chunk = chunk_of(link, message, kind, seq);
  while (Clock::now() < until) {
    if (link.write(chunk, std::min(until, Clock::now() + 100ms)) == wpg::IoStatus::closed)
      return;
    if (kind == Flood::new_frames)
      chunk = chunk_of(link, message, kind, seq);
  }
}

/// The message of the IoError `open` throws, and how long it took; fails the test if none.
std::pair<std::string, double> hello_failure(const std::string& address) {
  const auto t0 = Clock::now();
  try {
    (void)wpg::PlateDriver::open(address, kParams);
    ADD_FAILURE() << "the handshake succeeded";
  } catch (const wpg::IoError& e) {
    return {e.what(), seconds_since(t0)};
  }
  return {"no IoError", seconds_since(t0)};
}

/// The RigFault of `driver.stop()`, and how long it took.
std::pair<wpg::RigFault, double> stop_failure(wpg::PlateDriver& driver) {
  const auto t0 = Clock::now();
  const wpg::RigStatus status = driver.stop();
  const double took = seconds_since(t0);
  if (status.ok()) {
    ADD_FAILURE() << "stop() succeeded";
    return {{}, took};
  }
  return {status.fault(), took};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ----- the hello -----

TEST(HostileRig, AFloodOfOtherFramesDoesNotExtendTheHello) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (await_hello(link, until))  // never answered: Status after Status instead
      flood(link, until, p::Status{}, Flood::same_frames);
  });
  const auto [what, took] = hello_failure(rig.address());
  EXPECT_TRUE(contains(what, "did not answer hello within 200 ms")) << what;
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

TEST(HostileRig, ASilentRigFailsTheHelloAtItsDeadline) {
  FakeRig rig(await_hangup);
  const auto [what, took] = hello_failure(rig.address());
  EXPECT_TRUE(contains(what, "did not answer hello within 200 ms")) << what;
  EXPECT_GE(took, kHelloDeadline - 0.01);
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

TEST(HostileRig, TornFramesFailTheHelloAtItsDeadlineAndAreCounted) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (const auto nonce = await_hello(link, until))
      flood(link, until, p::HelloReply{.nonce = *nonce}, Flood::torn_frames);
  });
  const auto [what, took] = hello_failure(rig.address());
  EXPECT_TRUE(contains(what, "did not answer hello within 200 ms; it sent ")) << what;
  EXPECT_TRUE(contains(what, " frames this driver cannot parse")) << what;
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

TEST(HostileRig, AHugeClaimedSampleRateIsRefusedByNameBeforeAnythingIsAllocated) {
  // At 1e9 Hz one period of 1 s is 8 GB of setpoints: the host refuses the rig at the hello.
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    (void)answer_hello(link, until, {.info = {.sample_rate_hz = 1e9}});
  });
  const auto [what, took] = hello_failure(rig.address());
  EXPECT_TRUE(contains(what, "rig at tcp://127.0.0.1:")) << what;
  EXPECT_TRUE(contains(what,
                       "claims a sample rate of 1e+09 Hz, above this host's limit of "
                       "1e+05 Hz"))
      << what;
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

TEST(HostileRig, EveryClaimBeyondTheHostsLimitsIsRefusedByName) {
  struct Case {
    wpg::RigInfo info;
    const char* says;
  };
  const Case cases[] = {
      {{.sample_rate_hz = wpg::DriverLimits::max_sample_rate_hz * 2},
       "claims a sample rate of 2e+05 Hz, above this host's limit of 1e+05 Hz"},
      {{.sample_rate_hz = 1000.0, .limits = {.max_period_s = 2000.0}},
       "claims a longest period of 2000 s at 1000 Hz, 2e+06 samples per period, above this "
       "host's limit of 1048576 samples"},
      {{.limits = {.max_periods = wpg::DriverLimits::max_periods + 1}},
       "claims runs of up to 100001 periods, above this host's limit of 100000 periods"},
  };
  for (const Case& c : cases) {
    FakeRig rig([&c](wpg::RigLink& link, Clock::time_point until) {
      (void)answer_hello(link, until, {.info = c.info});
    });
    const auto [what, took] = hello_failure(rig.address());
    EXPECT_TRUE(contains(what, c.says)) << what;
    EXPECT_LT(took, kHelloDeadline + 1.0);
  }
  // At the limits, the rig is accepted.
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    (void)answer_hello(link, until,
                       {.info = {.sample_rate_hz = wpg::DriverLimits::max_sample_rate_hz,
                                 .limits = {.max_period_s = 10.0,
                                            .max_periods = wpg::DriverLimits::max_periods}}});
  });
  EXPECT_NO_THROW((void)wpg::PlateDriver::open(rig.address(), kParams));
}

TEST(HostileRig, AnotherProtocolVersionIsRefusedByName) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    (void)answer_hello(link, until, {.version = p::kVersion + 1});
  });
  const auto [what, took] = hello_failure(rig.address());
  const std::string expected = "speaks protocol version " + std::to_string(p::kVersion + 1) +
                               ", this driver version " + std::to_string(p::kVersion);
  EXPECT_TRUE(contains(what, expected)) << what;
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

TEST(HostileRig, ARigThatHangsUpInTheMiddleOfItsHelloReplyIsAnIoError) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (const auto nonce = await_hello(link, until)) {
      const auto bytes = frame_bytes(link, p::HelloReply{.nonce = *nonce}, 1);
      (void)link.write(std::span(bytes).first(bytes.size() / 2), until);
    }
  });
  const auto [what, took] = hello_failure(rig.address());
  EXPECT_TRUE(contains(what, "closed the link during hello")) << what;
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

TEST(HostileRig, ATrickleOfBytesDoesNotExtendTheHello) {
  // A valid reply, one byte every 20 ms: it would take about 2 s to arrive.
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (const auto nonce = await_hello(link, until)) {
      const auto bytes = frame_bytes(link, p::HelloReply{.nonce = *nonce}, 1);
      for (std::size_t i = 0; i < bytes.size() && Clock::now() < until; ++i) {
        if (link.write(std::span(bytes).subspan(i, 1), until) != wpg::IoStatus::ok)
          return;
        std::this_thread::sleep_for(20ms);
      }
    }
  });
  const auto [what, took] = hello_failure(rig.address());
  EXPECT_TRUE(contains(what, "did not answer hello within 200 ms")) << what;
  EXPECT_LT(took, kHelloDeadline + 1.0);
}

// ----- commands and runs -----

TEST(HostileRig, AFloodOfNewFramesDoesNotExtendACommand) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (answer_hello(link, until))  // then Status after Status, never an Ack
      flood(link, until, p::Status{}, Flood::new_frames);
  });
  wpg::PlateDriver driver = wpg::PlateDriver::open(rig.address(), kParams);
  const auto [fault, took] = stop_failure(driver);
  EXPECT_EQ(fault.code, wpg::RigFaultCode::timeout) << fault.detail;
  EXPECT_TRUE(fault.recoverable);
  EXPECT_TRUE(contains(fault.detail, "no reply to a command after 2 attempts of 50 ms"))
      << fault.detail;
  EXPECT_LT(took, kCommandDeadline + 1.0);
}

TEST(HostileRig, AFloodOfDuplicatesDoesNotExtendACommand) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (answer_hello(link, until))  // frame 2, then frame 2 again and again
      flood(link, until, p::Status{}, Flood::same_frames);
  });
  wpg::PlateDriver driver = wpg::PlateDriver::open(rig.address(), kParams);
  const auto [fault, took] = stop_failure(driver);
  EXPECT_EQ(fault.code, wpg::RigFaultCode::timeout) << fault.detail;
  EXPECT_LT(took, kCommandDeadline + 1.0);
  EXPECT_GT(driver.stats().duplicate_frames, 0u);
}

TEST(HostileRig, AFloodOfTornFramesDoesNotExtendACommand) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (answer_hello(link, until))
      flood(link, until, p::Status{}, Flood::torn_frames);
  });
  wpg::PlateDriver driver = wpg::PlateDriver::open(rig.address(), kParams);
  const auto [fault, took] = stop_failure(driver);
  EXPECT_EQ(fault.code, wpg::RigFaultCode::timeout) << fault.detail;
  EXPECT_LT(took, kCommandDeadline + 1.0);
  EXPECT_GT(driver.stats().bad_frames, 0u);
}

TEST(HostileRig, ASilentRigFailsACommandAtItsDeadline) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (answer_hello(link, until))
      await_hangup(link, until);
  });
  wpg::PlateDriver driver = wpg::PlateDriver::open(rig.address(), kParams);
  const auto [fault, took] = stop_failure(driver);
  EXPECT_EQ(fault.code, wpg::RigFaultCode::timeout) << fault.detail;
  EXPECT_GE(took, (kParams.retries + 1) * kParams.reply_timeout_ms / 1000.0 - 0.01);
  EXPECT_LT(took, kCommandDeadline + 1.0);
}

TEST(HostileRig, ARigThatHangsUpInTheMiddleOfAnAckIsALostLink) {
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (!answer_hello(link, until))
      return;
    p::Frame f;
    while (link.receive(f, until) == wpg::IoStatus::ok) {
      if (p::is_command(p::type_of(f.message))) {
        const auto bytes = frame_bytes(link, p::Ack{.command_seq = f.seq}, 2);
        (void)link.write(std::span(bytes).first(bytes.size() / 2), until);
        return;
      }
    }
  });
  wpg::PlateDriver driver = wpg::PlateDriver::open(rig.address(), kParams);
  const auto [fault, took] = stop_failure(driver);
  EXPECT_EQ(fault.code, wpg::RigFaultCode::communication) << fault.detail;
  EXPECT_FALSE(fault.recoverable);
  EXPECT_TRUE(contains(fault.detail, "the rig closed the link")) << fault.detail;
  EXPECT_LT(took, kCommandDeadline + 1.0);
}

TEST(HostileRig, ARunThatNeverEndsFailsAtTwiceItsDurationHoweverMuchTheRigSends) {
  // The rig acks every command, then reports "running" faster than the driver reads, forever.
  FakeRig rig([](wpg::RigLink& link, Clock::time_point until) {
    if (!answer_hello(link, until))
      return;
    std::uint32_t next_seq = 2;  // after the HelloReply's
    std::optional<std::uint32_t> run_seq;
    p::Frame f;
    while (Clock::now() < until) {
      const wpg::IoStatus got = link.receive(f, run_seq ? Clock::now() : Clock::now() + 10ms);
      if (got == wpg::IoStatus::closed)
        return;
      p::Snapshot snapshot{.state = run_seq ? p::RigState::running : p::RigState::idle};
      if (got == wpg::IoStatus::ok && p::is_command(p::type_of(f.message))) {
        if (std::holds_alternative<p::Start>(f.message)) {
          run_seq = f.seq;
          snapshot.state = p::RigState::running;
        }
        if (link.send(p::Ack{.command_seq = f.seq, .snapshot = snapshot}, next_seq++, until) ==
            wpg::IoStatus::closed)
          return;
      }
      if (run_seq) {
        const p::Status status{.snapshot = snapshot, .run_seq = *run_seq};
        if (link.write(chunk_of(link, status, Flood::new_frames, next_seq), until) ==
            wpg::IoStatus::closed)
          return;
      }
    }
  });
  wpg::PlateDriver driver = wpg::PlateDriver::open(rig.address(), kParams);
  const wpg::RunRequest request{.period_s = 0.2, .periods = 1};
  const std::vector<double> setpoints(driver.info().samples_per_period(request.period_s), 0.0);
  wpg::StrokeRecord record;
  const auto t0 = Clock::now();
  const wpg::RigStatus status = driver.run(setpoints, request, record);
  const double took = seconds_since(t0);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.fault().code, wpg::RigFaultCode::timeout) << status.fault().detail;
  EXPECT_TRUE(contains(status.fault().detail, "did not end within twice its duration"))
      << status.fault().detail;
  // Twice the run's 0.2 s plus 1 s, then the Stop command that follows.
  const double deadline = 2 * 0.2 + 1.0 + kCommandDeadline;
  EXPECT_GE(took, 2 * 0.2 + 1.0 - 0.01);
  EXPECT_LT(took, deadline + 1.0);
}

}  // namespace test_hostile_rig
