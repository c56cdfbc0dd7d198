/// @file
/// @brief RigEmulator: the rig side of the protocol (docs/protocol.md), with a MockPlate behind it
/// and optional fault injection. wpg-rig-sim serves it; the tests run it in-process.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/core/random.hpp>
#include <wpg/driver/protocol.hpp>
#include <wpg/driver/rig_link.hpp>
#include <wpg/rig/mock_plate.hpp>

namespace wpg {

/// Parameters of RigEmulator: the plate, the pacing, and the faults to inject.
struct RigEmulatorParams {
  /// The simulated plate (wpg-rig-sim --seed N uses MockPlateParams{.seed = N}).
  MockPlateParams plate = {};
  /// Release samples on the rig's clock (a real rig's pace) instead of as fast as possible.
  bool realtime = false;
  /// Period of the Status heartbeat [ms].
  int status_period_ms = 20;
  /// Probability that a frame, in either direction, is dropped.
  double drop_rate = 0.0;
  /// Probability that a sent frame has one bit flipped.
  double corrupt_rate = 0.0;
  /// Probability that a sent frame is sent twice.
  double duplicate_rate = 0.0;
  /// Delay before every sent frame [ms].
  int delay_ms = 0;
  /// Close the connection once, after sending this many frames in total (0: never); on a serial
  /// line, reset instead: ignore everything until a new Hello (the host then times out).
  std::uint64_t disconnect_after = 0;
  /// Stop answering once, after sending this many frames in total, until the host disconnects
  /// (0: never); the next connection is served normally. On a serial line, where a disconnect
  /// cannot be seen, the stall lasts until serve() is told to stop.
  std::uint64_t stall_after = 0;
  /// Latch a non-recoverable hardware fault once, after sending this many frames (0: never).
  std::uint64_t fault_after = 0;
  /// Probability that a sample batch carries a NaN or out-of-range value.
  double nan_samples = 0.0;
  /// Seed of the fault injector (independent of the plate's seed).
  std::uint64_t injection_seed = 1;
  /// A TCP client that sends no frame for this long is disconnected, so that an idle connection
  /// cannot hold the rig [ms]. A serial line has no connection to end: there it does nothing.
  int idle_timeout_ms = 10000;

  void validate() const {
    constexpr const char* kWho = "RigEmulatorParams";
    plate.validate();
    if (status_period_ms < 1 || status_period_ms > 10000)
      detail::fail(kWho, "status_period_ms", "in [1, 10000]", status_period_ms);
    detail::require_in_closed(kWho, "drop_rate", drop_rate, 0.0, 1.0);
    detail::require_in_closed(kWho, "corrupt_rate", corrupt_rate, 0.0, 1.0);
    detail::require_in_closed(kWho, "duplicate_rate", duplicate_rate, 0.0, 1.0);
    detail::require_in_closed(kWho, "nan_samples", nan_samples, 0.0, 1.0);
    if (delay_ms < 0 || delay_ms > 60000)
      detail::fail(kWho, "delay_ms", "in [0, 60000]", delay_ms);
    if (idle_timeout_ms < 1 || idle_timeout_ms > 86400000)
      detail::fail(kWho, "idle_timeout_ms", "in [1, 86400000]", idle_timeout_ms);
  }
};

/// The rig side of the protocol over a MockPlate. One connection at a time; the plate, the
/// latched fault and the one-shot fault injections persist across connections, as a real
/// controller's would. It acknowledges a Start before it plays the run, plays the plate piecewise
/// while it streams the samples and reads the link, and answers Resend from the run's record.
class RigEmulator {
 public:
  explicit RigEmulator(RigEmulatorParams params = {})
      : m_params((params.validate(), params)),
        m_plate(m_params.plate),
        m_injector(m_params.injection_seed) {}

  const MockPlate& plate() const noexcept { return m_plate; }
  const RigEmulatorParams& params() const noexcept { return m_params; }

  /// Longest wait for the host to take one frame: a host that does not read loses frames (which
  /// the protocol recovers) but cannot hold the rig, or a request to stop, for longer.
  static constexpr std::chrono::milliseconds kMaxWriteWait{250};
  /// Most samples played between two reads of the link, so that the host is heard while the plate
  /// plays (the settling periods are played but not streamed).
  static constexpr std::size_t kStepsPerRead = 1000;

  /// Serves one connection until the peer closes it, the emulator disconnects on purpose (an
  /// injection, or a TCP client idle for idle_timeout_ms), or `stop` turns true: seen within
  /// kMaxWriteWait plus a status period, whatever the peer does.
  void serve(RigLink& link, const std::atomic<bool>& stop) {
    m_link = &link;
    m_stop = &stop;
    m_serial = ::isatty(link.transport().fd()) != 0;
    m_open = true;
    m_last_host = SteadyClock::now();
    m_next_status = m_last_host + status_period();
    m_have_reply = false;
    protocol::Frame frame;
    while (m_open && !stopping()) {
      const auto now = SteadyClock::now();
      if (m_stalled) {
        // A hung controller: it drains its input but neither acts nor answers.
        if (link.receive(frame, now + status_period()) == IoStatus::closed)
          break;
        continue;
      }
      if (!m_serial && now - m_last_host > std::chrono::milliseconds(m_params.idle_timeout_ms)) {
        link.transport().close();  // an idle client must not hold the rig
        break;
      }
      auto deadline = std::min(m_next_status, now + status_period());
      if (m_state == protocol::RigState::running)
        deadline = std::min(deadline, next_batch_due());
      const IoStatus got = link.receive(frame, deadline);
      if (got == IoStatus::closed)
        break;
      if (got == IoStatus::ok && !drop())
        handle(frame);
      if (!m_open)
        break;
      tick();
    }
    if (m_state == protocol::RigState::running) {
      m_open = false;  // nobody to tell
      latch({RigFaultCode::communication, true, "rig: the link closed mid-run; motion stopped"});
    }
    m_stalled = false;  // an injected stall lasts until the host disconnects
    m_link = nullptr;
    m_stop = nullptr;
  }

  /// Serves a TCP listener: one client after another until `stop`. A client that connects while
  /// another is served is refused (refuse_others()).
  void serve(TcpListener& listener, const std::atomic<bool>& stop) {
    while (!stop.load(std::memory_order_relaxed)) {
      Transport client = listener.accept(SteadyClock::now() + status_period());
      if (!client.is_open())
        continue;
      RigLink link(std::move(client));
      m_listener = &listener;
      serve(link, stop);
      m_listener = nullptr;
    }
  }

 private:
  using Clock = SteadyClock;
  /// How often an injected delay looks whether serve() is told to stop.
  static constexpr std::chrono::milliseconds kStopPoll{10};

  std::chrono::milliseconds status_period() const {
    return std::chrono::milliseconds(m_params.status_period_ms);
  }

  bool stopping() const noexcept { return m_stop->load(std::memory_order_relaxed); }
  bool chance(double p) noexcept { return p > 0.0 && detail::uniform01(m_injector) < p; }
  bool drop() noexcept { return chance(m_params.drop_rate); }

  protocol::Snapshot snapshot() const noexcept {
    return {m_state, m_fault ? protocol::wire_code(m_fault->code) : std::uint8_t{0},
            m_fault && m_fault->recoverable, m_held_z_m};
  }

  /// Sends one frame through the fault injector; counts it for the one-shot injections. Sends
  /// nothing once serve() is told to stop.
  void send(const protocol::Message& message) {
    if (!m_open || m_await_hello || stopping())
      return;
    ++m_frames_sent;
    if (m_params.delay_ms > 0) {
      const auto until = Clock::now() + std::chrono::milliseconds(m_params.delay_ms);
      while (!stopping() && Clock::now() < until)  // a stop request cuts the delay short
        std::this_thread::sleep_for(std::min<Clock::duration>(until - Clock::now(), kStopPoll));
      if (stopping())
        return;
    }
    const auto bytes = m_link->encode(message, ++m_seq);
    const auto deadline =
        Clock::now() +
        std::min<Clock::duration>(std::chrono::milliseconds(m_watchdog_ms), kMaxWriteWait);
    if (!drop()) {
      if (chance(m_params.corrupt_rate)) {
        const auto at = static_cast<std::size_t>(detail::uniform01(m_injector) *
                                                 static_cast<double>(bytes.size() - 1));
        bytes[at] ^= static_cast<std::uint8_t>(1u << (m_frames_sent % 8));
      }
      const int copies = chance(m_params.duplicate_rate) ? 2 : 1;
      for (int c = 0; c < copies; ++c) {
        if (m_link->write(bytes, deadline) == IoStatus::closed)
          m_open = false;
      }
    }
    if (m_frames_sent == m_params.disconnect_after) {
      // A socket is closed; a serial line cannot be, so the controller resets instead: it
      // ignores everything but a new Hello, and the host times out.
      if (m_serial)
        m_await_hello = true;
      else
        m_link->transport().close();
      m_open = false;
    }
    if (m_frames_sent == m_params.stall_after)
      m_stalled = true;
    if (m_frames_sent == m_params.fault_after) {
      latch({RigFaultCode::hardware, false,
             "RigEmulator: injected hardware fault (fault_after = " +
                 std::to_string(m_params.fault_after) + " frames)"});
    }
  }

  void send_status() {
    protocol::Status s;
    s.snapshot = snapshot();
    s.run_seq = m_run_seq;
    // The samples of the run recorded so far (the settling ones are not recorded).
    s.recorded_samples = static_cast<std::uint32_t>(
        std::min<std::size_t>(m_played > m_settling_samples ? m_played - m_settling_samples : 0,
                              static_cast<std::size_t>(m_record.size())));
    s.start_time_s = m_record.start_time_s;
    if (m_fault)
      s.detail.assign(m_fault->detail);
    m_next_status = Clock::now() + status_period();
    send(s);
    if (m_open && m_listener != nullptr)
      refuse_others();
  }

  /// Tells every client waiting on the listener that the rig serves another host (a Nack busy
  /// with command_seq 0, outside the fault injector), and hangs up on it; unless the host served
  /// has hung up, and the next client is to be served.
  void refuse_others() {
    char byte = 0;
    if (::recv(m_link->transport().fd(), &byte, 1, MSG_PEEK | MSG_DONTWAIT) == 0)
      return;  // the end of the connection is waiting to be read
    for (;;) {
      Transport client = m_listener->accept(Clock::now());
      if (!client.is_open())
        return;
      RigLink other(std::move(client));
      protocol::Nack refusal{
          .command_seq = 0, .code = protocol::NackCode::busy, .snapshot = snapshot()};
      refusal.detail.assign("rig: serving another host; try again once it disconnects");
      (void)other.send(refusal, 1, Clock::now() + kMaxWriteWait);
      // Read what the client sent so far (its Hello): a socket closed with unread input would be
      // reset, and the reset could discard the refusal before the client reads it.
      std::array<std::uint8_t, 256> input;
      std::size_t got = 0;
      while (other.transport().read_some(input, got, Clock::now()) == IoStatus::ok) {
      }
    }
  }

  /// Latches `fault`: the motion stops and parks, the upload is discarded.
  void latch(RigFault fault) {
    const bool was_faulted = m_fault.has_value();
    if (m_state == protocol::RigState::running || !was_faulted) {
      (void)m_plate.stop();
      m_held_z_m = 0.0;
    }
    if (!was_faulted)
      m_fault = std::move(fault);
    m_state = protocol::RigState::fault;
    m_upload_size = 0;
    m_received = 0;
    if (!m_in_latch) {
      m_in_latch = true;
      send_status();
      m_in_latch = false;
    }
  }

  void handle(const protocol::Frame& frame) {
    using namespace protocol;
    m_last_host = Clock::now();
    if (m_await_hello && !std::holds_alternative<Hello>(frame.message))
      return;
    if (const auto* hello = std::get_if<Hello>(&frame.message)) {
      m_await_hello = false;
      m_watchdog_ms = std::max<int>(hello->watchdog_ms, 1);
      m_last_command = frame.seq;
      m_have_reply = false;
      m_run_seq = 0;  // a new session: the run ids of earlier ones mean nothing to it
      HelloReply reply;
      reply.nonce = hello->nonce;
      reply.info = m_plate.info();
      reply.max_trajectory_samples = max_samples();
      reply.snapshot = snapshot();
      send(reply);
      return;
    }
    if (const auto* resend = std::get_if<Resend>(&frame.message)) {
      resend_samples(*resend);
      return;
    }
    const Type type = type_of(frame.message);
    if (!is_command(type))
      return;  // heartbeats only feed the watchdog; rig-to-host types are ignored
    if (m_have_reply && frame.seq == m_last_command) {
      send(m_reply);  // a retry: answer again, do not act again
      return;
    }
    if (m_have_reply && frame.seq < m_last_command)
      return;  // stale
    m_last_command = frame.seq;
    m_reply = execute(frame);
    m_have_reply = true;
    send(m_reply);
    if (m_announce_run) {  // the run began, or faulted at once
      m_announce_run = false;
      send_status();
    }
  }

  std::uint32_t max_samples() const noexcept {
    const double n = m_plate.info().limits.max_period_s * m_plate.info().sample_rate_hz;
    return static_cast<std::uint32_t>(
        std::min(std::floor(n) + 1.0, static_cast<double>(protocol::kMaxTrajectorySamples)));
  }

  protocol::Message nack(const protocol::Frame& f, protocol::NackCode code,
                         std::string_view text = {}) const {
    protocol::Nack n{.command_seq = f.seq, .code = code, .snapshot = snapshot()};
    n.detail.assign(text.empty() && code == protocol::NackCode::fault_latched && m_fault
                        ? std::string_view(m_fault->detail)
                        : text);
    return n;
  }
  protocol::Message ack(const protocol::Frame& f) const {
    return protocol::Ack{.command_seq = f.seq, .snapshot = snapshot()};
  }

  protocol::Message execute(const protocol::Frame& f) {
    using namespace protocol;
    const bool running = m_state == RigState::running;
    const bool faulted = m_state == RigState::fault;
    if (std::holds_alternative<Stop>(f.message)) {
      m_state = faulted ? RigState::fault : RigState::idle;
      (void)m_plate.stop();
      m_held_z_m = 0.0;
      return ack(f);
    }
    if (std::holds_alternative<EmergencyStop>(f.message)) {
      latch({RigFaultCode::emergency_stop, false, "rig: emergency stop requested by the host"});
      return ack(f);
    }
    if (std::holds_alternative<ClearFault>(f.message)) {
      if (!faulted)
        return ack(f);
      if (!m_fault->recoverable && m_fault->code != RigFaultCode::emergency_stop)
        return nack(f, NackCode::not_recoverable, m_fault->detail);
      m_fault.reset();
      m_state = RigState::idle;
      return ack(f);
    }
    if (running)
      return nack(f, NackCode::busy, "rig: running; stop first");
    if (faulted)
      return nack(f, NackCode::fault_latched);
    if (const auto* begin = std::get_if<TrajectoryBegin>(&f.message)) {
      m_upload_size = 0;
      if (begin->samples == 0 || begin->samples > max_samples())
        return nack(f, NackCode::too_large,
                    "rig: a trajectory holds 1 to " + std::to_string(max_samples()) + " samples");
      m_upload.resize(begin->samples);  // bounded by max_samples()
      m_upload_size = begin->samples;
      m_upload_period_s = begin->period_s;
      m_upload_crc = begin->crc32;
      m_received = 0;
      return ack(f);
    }
    if (const auto* chunk = std::get_if<TrajectoryChunk>(&f.message)) {
      if (m_upload_size == 0)
        return nack(f, NackCode::no_trajectory, "rig: chunk without trajectory_begin");
      if (chunk->offset != m_received || chunk->count > m_upload_size - m_received)
        return nack(f, NackCode::out_of_order,
                    "rig: expected the chunk at offset " + std::to_string(m_received));
      std::copy_n(chunk->setpoints_m.begin(), chunk->count,
                  m_upload.begin() + static_cast<std::ptrdiff_t>(m_received));
      m_received += chunk->count;
      return ack(f);
    }
    const auto& start = std::get<Start>(f.message);
    if (m_upload_size == 0 || m_received != m_upload_size)
      return nack(f, NackCode::no_trajectory, "rig: start without a complete upload");
    const std::span<const double> setpoints(m_upload.data(), m_upload_size);
    m_upload_size = 0;  // one upload, one run: a fault never leaves a stale trajectory behind
    if (crc32_of(setpoints) != m_upload_crc)
      return nack(f, NackCode::checksum, "rig: the trajectory's CRC-32 does not match");
    const RunRequest request{.period_s = m_upload_period_s,
                             .periods = start.periods,
                             .settling_periods = start.settling_periods};
    try {  // checks the request as check_trajectory() does, on the held heave; plays nothing yet
      m_plate.begin_run(setpoints, request, m_record);
    } catch (const InvalidArgument& e) {
      return nack(f, NackCode::limit_violation, e.what());
    }
    // Acknowledged before it plays: tick() plays the run piecewise and streams it as it goes.
    m_run_seq = f.seq;
    m_held_z_m = setpoints[0];
    m_state = RigState::running;
    m_announce_run = true;
    m_played = 0;
    m_next_sample = 0;
    m_run_start = Clock::now();
    m_settling_samples = setpoints.size() * static_cast<std::size_t>(start.settling_periods);
    return ack(f);
  }

  /// When the next sample batch is due on the rig's clock.
  Clock::time_point next_batch_due() const {
    if (!m_params.realtime)
      return Clock::now();
    const std::size_t last =
        m_settling_samples + std::min<std::size_t>(m_next_sample + protocol::kMaxBatchSamples,
                                                   static_cast<std::size_t>(m_record.size()));
    return m_run_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                             static_cast<double>(last) / m_plate.info().sample_rate_hz));
  }

  /// Streams due samples, finishes runs, feeds the watchdog and the heartbeat.
  void tick() {
    using namespace protocol;
    if (m_state == RigState::running) {
      if (Clock::now() - m_last_host > std::chrono::milliseconds(m_watchdog_ms)) {
        latch({RigFaultCode::communication, true,
               "rig: watchdog: no frame from the host for " + std::to_string(m_watchdog_ms) +
                   " ms; motion stopped"});
        return;
      }
      if (Clock::now() >= next_batch_due())
        play_batch();
      if (m_state == RigState::running &&
          m_next_sample == static_cast<std::size_t>(m_record.size())) {
        m_state = RigState::idle;
        send_status();
      }
    }
    if (m_open && Clock::now() >= m_next_status)
      send_status();
  }

  /// Plays the plate on, at most kStepsPerRead samples, towards the end of the next batch, and
  /// sends the batch once it is recorded. A fault of the plate ends the run: the plate stopped
  /// and parked by itself, as MockPlate::run() does.
  void play_batch() {
    const std::size_t n = std::min(protocol::kMaxBatchSamples,
                                   static_cast<std::size_t>(m_record.size()) - m_next_sample);
    const std::size_t target = m_settling_samples + m_next_sample + n;
    const std::size_t steps = std::min(kStepsPerRead, target - m_played);
    const RigStatus status = m_plate.advance_run(steps);
    m_played += steps;
    if (!status.ok()) {
      m_held_z_m = 0.0;
      m_fault = status.fault();
      m_state = protocol::RigState::fault;
      send_status();
      return;
    }
    if (m_played < target)
      return;
    send_batch(m_next_sample, n);
    m_next_sample += n;
  }

  /// Sends again what the host asks for of the current or last run, as far as it is recorded.
  void resend_samples(const protocol::Resend& r) {
    if (r.run_seq == 0 || r.run_seq != m_run_seq)
      return;  // a run this session does not hold
    const std::size_t end =
        std::min<std::size_t>(std::size_t{r.first_index} + r.count, m_next_sample);
    for (std::size_t first = r.first_index; first < end; first += protocol::kMaxBatchSamples)
      send_batch(first, std::min(protocol::kMaxBatchSamples, end - first));
  }

  /// Sends the recorded samples [first, first + n) of the run, n at most kMaxBatchSamples.
  void send_batch(std::size_t first, std::size_t n) {
    protocol::SampleBatch batch;
    batch.run_seq = m_run_seq;
    batch.first_index = static_cast<std::uint32_t>(first);
    batch.count = static_cast<std::uint8_t>(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<Index>(first + k);
      batch.samples[k] = {m_record.z_command_m(i), m_record.z_measured_m(i), m_record.x_rad(i),
                          m_record.force_n(i)};
    }
    if (chance(m_params.nan_samples)) {
      auto& s = batch.samples[static_cast<std::size_t>(detail::uniform01(m_injector) *
                                                       static_cast<double>(n))];
      if (detail::uniform01(m_injector) < 0.5)
        s.force_n = std::numeric_limits<double>::quiet_NaN();
      else
        s.z_measured_m = 1.0e3;  // far beyond any heave travel
    }
    send(batch);
  }

  RigEmulatorParams m_params;
  MockPlate m_plate;
  Rng m_injector;
  RigLink* m_link = nullptr;
  const std::atomic<bool>* m_stop = nullptr;
  TcpListener* m_listener = nullptr;  // others to refuse while a client is served
  bool m_serial = false;
  bool m_open = false;
  bool m_stalled = false;
  bool m_await_hello = false;
  std::uint64_t m_frames_sent = 0;
  std::uint32_t m_seq = 0;
  int m_watchdog_ms = 200;
  Clock::time_point m_last_host{}, m_next_status{}, m_run_start{};
  std::uint32_t m_last_command = 0;
  bool m_have_reply = false;
  protocol::Message m_reply{};
  protocol::RigState m_state = protocol::RigState::idle;
  std::optional<RigFault> m_fault;
  bool m_in_latch = false;
  bool m_announce_run = false;
  double m_held_z_m = 0.0;
  std::vector<double> m_upload;
  std::size_t m_upload_size = 0, m_received = 0;
  double m_upload_period_s = 1.0;
  std::uint32_t m_upload_crc = 0;
  std::uint32_t m_run_seq = 0;
  StrokeRecord m_record;
  std::size_t m_played = 0;  // samples of the run played so far, settling ones included
  std::size_t m_next_sample = 0, m_settling_samples = 0;
};

}  // namespace wpg
