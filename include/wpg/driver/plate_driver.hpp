/// @file
/// @brief PlateDriver: the RigInterface model that drives a plate controller over the rig
/// protocol (docs/protocol.md), on TCP or a serial line.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <wpg/core/error.hpp>
#include <wpg/driver/protocol.hpp>
#include <wpg/driver/rig_link.hpp>
#include <wpg/driver/transport.hpp>
#include <wpg/rig/rig_interface.hpp>
#include <wpg/rig/stroke_record.hpp>

namespace wpg {

/// Timing of PlateDriver. Every wait is bounded by one of these.
struct PlateDriverParams {
  /// Longest wait for the rig's HelloReply, retries included [ms].
  int connect_timeout_ms = 2000;
  /// Wait for the Ack or Nack of one attempt of a command [ms].
  int reply_timeout_ms = 100;
  /// Attempts of a command after the first, with the same sequence number (the rig answers a
  /// repeat without acting twice); also the Starts after the first, and the rounds of Resend
  /// without an answer, that a run tries. At 5 % loss each way an attempt fails one time in ten,
  /// and all 7 one time in 10^7: a run of 400 trials of 17 commands each completes but about once
  /// in 1700 runs.
  int retries = 6;
  /// Longest silence from the rig during a run (its Status comes every status period) [ms].
  int silence_timeout_ms = 250;
  /// Period of the host heartbeat during a run [ms].
  int heartbeat_period_ms = 20;
  /// The rig's watchdog, sent in Hello: it stops a run after this long without a host frame [ms].
  int watchdog_ms = 200;

  void validate() const {
    constexpr const char* kWho = "PlateDriverParams";
    const auto in = [&](const char* name, int v, int lo, int hi) {
      if (v < lo || v > hi)
        detail::fail(kWho, name, "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
    };
    in("connect_timeout_ms", connect_timeout_ms, 1, 600000);
    in("reply_timeout_ms", reply_timeout_ms, 1, 60000);
    in("retries", retries, 0, 100);
    in("silence_timeout_ms", silence_timeout_ms, 1, 600000);
    in("watchdog_ms", watchdog_ms, 2, 65535);
    in("heartbeat_period_ms", heartbeat_period_ms, 1, watchdog_ms / 2);
  }
};

/// The most a rig's HelloReply may ask this host to allocate. PlateDriver refuses a rig beyond
/// them at the hello, naming the field and the limit, before it sizes anything by them. (A
/// SampleBatch holds at most protocol::kMaxBatchSamples samples and an upload at most
/// protocol::kMaxTrajectorySamples setpoints: the codec refuses larger counts.)
struct DriverLimits {
  /// Highest sample rate [Hz]: every second of a period costs this many setpoints, and every
  /// recorded second four times as many doubles.
  static constexpr double max_sample_rate_hz = 100000.0;
  /// Most setpoints in one period of the rig's longest period, max_period_s * sample_rate_hz:
  /// the trajectory a learner samples.
  static constexpr double max_period_samples = protocol::kMaxTrajectorySamples;
  /// Most periods, settling included, the rig may allow in one run (limits.max_periods): the
  /// record of a run holds periods * samples per period samples.
  static constexpr int max_periods = 100000;
};

/// What the driver saw on the link.
struct PlateDriverStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t bad_frames = 0;         ///< COBS, CRC or layout errors
  std::uint64_t duplicate_frames = 0;   ///< rig frames with an old sequence number
  std::uint64_t lost_frames = 0;        ///< gaps in the rig's sequence numbers
  std::uint64_t retries = 0;            ///< command attempts after the first
  std::uint64_t requested_samples = 0;  ///< samples asked for again with Resend
  std::uint64_t lost_samples = 0;       ///< samples still missing when a run gave up on them
};

/// Drives a plate controller that speaks the rig protocol. Models RigInterface:
/// - run() uploads the one-period trajectory in chunks with a CRC-32 over the whole, starts
///   settling + recorded periods, and collects the sample batches into the record; it repeats a
///   Start whose run shows no sign of life (an Ack, a batch or a Status of it) and asks again,
///   with Resend, for the samples missing at the end of the run, so that a run survives lost
///   frames;
/// - run() checks the trajectory as the rig will (check_trajectory() on info() and the held heave
///   of the rig's last snapshot) and throws TrajectoryRejected before it uploads anything; should
///   the rig refuse it for its limits all the same, that throws TrajectoryRejected with the
///   rig's message, before anything moves;
/// - every failure comes back as a RigFault: a lost link is non-recoverable (reconnect, then
///   `wpg-learn --resume`), timeouts, lost samples, bad samples and the rig's own recoverable
///   faults are recoverable. A recoverable fault latched on the rig is cleared by the next run(),
///   which uploads afresh: nothing from before a fault is ever replayed.
/// The plate's state lives in the rig, so the driver is not a CheckpointableRig.
class PlateDriver {
 public:
  /// Handshakes over `transport`. Throws IoError if the rig does not answer within
  /// connect_timeout_ms (whatever it sends meanwhile), refuses the connection as busy (it serves
  /// another host), speaks another protocol version, reports invalid information (a RigInfo that
  /// fails RigInfo::validate(), or a max_trajectory_samples of 0), or claims more than this host
  /// allows (DriverLimits).
  explicit PlateDriver(Transport transport, PlateDriverParams params = {})
      : m_params((params.validate(), params)), m_link(std::move(transport)) {
    handshake();
  }

  /// Opens `address` (`tcp://HOST:PORT` or `serial:PATH[@BAUD]`) and handshakes.
  static PlateDriver open(std::string_view address, PlateDriverParams params = {}) {
    params.validate();
    return PlateDriver(
        open_transport(address, std::chrono::milliseconds(params.connect_timeout_ms)), params);
  }

  const RigInfo& info() const noexcept { return m_info; }
  const PlateDriverParams& params() const noexcept { return m_params; }

  PlateDriverStats stats() const noexcept {
    PlateDriverStats s = m_stats;
    const LinkStats l = m_link.stats();
    s.frames_sent = l.frames_sent;
    s.frames_received = l.frames_received;
    s.bad_frames = l.bad_frames;
    return s;
  }

  /// See RigInterface. Throws TrajectoryRejected, before anything is allocated or uploaded, if
  /// check_trajectory() refuses the request against the rig's info() and the held heave of its
  /// last snapshot, or if the trajectory has more setpoints than the rig accepts; and with the
  /// rig's message if the rig refuses it for its limits all the same.
  RigStatus run(std::span<const double> setpoints, const RunRequest& request,
                StrokeRecord& record) {
    using namespace protocol;
    if (m_lost)
      return *m_lost;
    drain();  // the rig's latest snapshot: where it holds the heave now
    check_trajectory(m_info, setpoints, request, m_held_z_m);
    const std::size_t n = setpoints.size();
    if (n > m_max_samples)
      detail::fail<TrajectoryRejected>(
          "PlateDriver::run", "setpoints length",
          "<= " + std::to_string(m_max_samples) + " (the rig's largest trajectory)", n);
    const TrajectoryBegin begin{request.period_s, static_cast<std::uint32_t>(n),
                                crc32_of(setpoints)};
    Reply reply = command(begin);
    if (reply.kind == Reply::refused && reply.nack.code == NackCode::fault_latched &&
        reply.nack.snapshot.recoverable) {
      reply = command(ClearFault{});  // a recoverable fault of an earlier run: start afresh
      if (reply.kind == Reply::acked)
        reply = command(begin);
    }
    for (std::size_t offset = 0; offset < n && reply.kind == Reply::acked;
         offset += kMaxChunkSamples) {
      TrajectoryChunk chunk;
      chunk.offset = static_cast<std::uint32_t>(offset);
      chunk.count = static_cast<std::uint8_t>(std::min(kMaxChunkSamples, n - offset));
      std::copy_n(setpoints.begin() + static_cast<std::ptrdiff_t>(offset), chunk.count,
                  chunk.setpoints_m.begin());
      reply = command(chunk);
    }
    if (reply.kind != Reply::acked)
      return refused(reply);
    // Before the start: nothing allocates while the plate moves.
    record.prepare(m_info.sample_rate_hz, request.period_s, request.periods);
    m_have.assign(static_cast<std::size_t>(record.size()), false);
    const double duration_s = static_cast<double>(n) *
                              (request.settling_periods + request.periods) / m_info.sample_rate_hz;
    return start_and_collect(Start{request.settling_periods, request.periods}, record, duration_s);
  }

  /// Brings the heave to rest (controlled stop). Safe at any time.
  RigStatus stop() { return simple(protocol::Stop{}, "stop"); }

  /// Emergency stop: the rig stops at once and latches an emergency_stop fault, which only
  /// clear_fault() releases.
  RigStatus emergency_stop() { return simple(protocol::EmergencyStop{}, "emergency stop"); }

  /// Clears a latched fault (an operator's action: also releases an emergency stop). Fails for a
  /// fault that needs a person at the rig.
  RigStatus clear_fault() { return simple(protocol::ClearFault{}, "clear fault"); }

 private:
  using Clock = SteadyClock;

  struct Reply {
    enum Kind { acked, refused, failed } kind = failed;
    protocol::Nack nack{};
    RigFault fault{};
  };

  static std::chrono::milliseconds ms(int v) { return std::chrono::milliseconds(v); }

  void handshake() {
    std::random_device entropy;
    const std::uint32_t nonce = entropy();
    const auto give_up = Clock::now() + ms(m_params.connect_timeout_ms);
    const protocol::Hello hello{protocol::kVersion,
                                static_cast<std::uint16_t>(m_params.watchdog_ms), nonce};
    const std::uint32_t seq = ++m_seq;
    const std::uint64_t bad_before = m_link.stats().bad_frames;
    protocol::Frame frame;
    while (Clock::now() < give_up) {
      if (m_link.send(hello, seq, give_up) == IoStatus::closed)
        break;
      const auto attempt = std::min(give_up, Clock::now() + ms(m_params.reply_timeout_ms));
      for (;;) {
        const IoStatus s = m_link.receive(frame, attempt);
        if (s == IoStatus::closed)
          throw IoError("rig at " + m_link.transport().name() + " closed the link during hello");
        if (s == IoStatus::timeout)
          break;
        if (const auto* refusal = std::get_if<protocol::Nack>(&frame.message);
            refusal != nullptr && refusal->command_seq == 0 &&
            refusal->code == protocol::NackCode::busy)
          throw IoError("rig at " + m_link.transport().name() + " refused the connection: busy (" +
                        std::string(refusal->detail.view()) + ")");
        const auto* reply = std::get_if<protocol::HelloReply>(&frame.message);
        if (reply == nullptr || reply->nonce != nonce) {
          if (Clock::now() >= attempt)
            break;   // a stream of other frames does not extend the attempt
          continue;  // left over from before this connection
        }
        if (reply->version != protocol::kVersion) {
          throw IoError("rig at " + m_link.transport().name() + " speaks protocol version " +
                        std::to_string(reply->version) + ", this driver version " +
                        std::to_string(protocol::kVersion) + "; update one of them");
        }
        try {
          reply->info.validate();
          if (reply->max_trajectory_samples < 1)
            detail::fail("HelloReply", "max_trajectory_samples", ">= 1",
                         reply->max_trajectory_samples);
        } catch (const InvalidArgument& e) {
          throw IoError("rig at " + m_link.transport().name() +
                        " reported invalid information: " + e.what());
        }
        check_host_limits(reply->info);
        m_info = reply->info;
        m_max_samples = reply->max_trajectory_samples;
        m_held_z_m = reply->snapshot.held_z_m;
        m_rig_seq = frame.seq;
        return;
      }
    }
    const std::uint64_t bad = m_link.stats().bad_frames - bad_before;
    throw IoError("rig at " + m_link.transport().name() + " did not answer hello within " +
                  std::to_string(m_params.connect_timeout_ms) + " ms" +
                  (bad == 0 ? std::string()
                            : "; it sent " + std::to_string(bad) +
                                  " frames this driver cannot parse (a torn link, or another "
                                  "protocol version?)"));
  }

  /// Throws IoError naming the first field of the rig's `info` beyond DriverLimits.
  void check_host_limits(const RigInfo& info) {
    const auto refuse = [&](const std::string& claim, const std::string& limit) {
      throw IoError("rig at " + m_link.transport().name() + " claims " + claim +
                    ", above this host's limit of " + limit +
                    "; check the rig's configuration (wpg::DriverLimits)");
    };
    using L = DriverLimits;
    if (info.sample_rate_hz > L::max_sample_rate_hz)
      refuse("a sample rate of " + detail::to_text(info.sample_rate_hz) + " Hz",
             detail::to_text(L::max_sample_rate_hz) + " Hz");
    const double period_samples = info.limits.max_period_s * info.sample_rate_hz;
    if (period_samples > L::max_period_samples)
      refuse("a longest period of " + detail::to_text(info.limits.max_period_s) + " s at " +
                 detail::to_text(info.sample_rate_hz) + " Hz, " + detail::to_text(period_samples) +
                 " samples per period",
             detail::to_text(L::max_period_samples) + " samples");
    if (info.limits.max_periods > L::max_periods)
      refuse("runs of up to " + std::to_string(info.limits.max_periods) + " periods",
             std::to_string(L::max_periods) + " periods");
  }

  enum class Got { frame, timeout, closed };

  /// The next new frame from the rig by `deadline`, sending heartbeats meanwhile. Drops
  /// duplicates and counts gaps by the rig's sequence numbers.
  Got receive(protocol::Frame& frame, Clock::time_point deadline) {
    for (;;) {
      const auto now = Clock::now();
      if (now >= m_next_heartbeat) {
        m_next_heartbeat = now + ms(m_params.heartbeat_period_ms);
        if (m_link.send(protocol::Heartbeat{}, ++m_seq, now + ms(m_params.watchdog_ms)) ==
            IoStatus::closed)
          return lose("the link to the rig failed while sending");
      }
      const IoStatus s = m_link.receive(frame, std::min(deadline, m_next_heartbeat));
      if (s == IoStatus::closed)
        return lose("the rig closed the link");
      if (s == IoStatus::timeout) {
        if (Clock::now() >= deadline)
          return Got::timeout;
        continue;
      }
      if (frame.seq <= m_rig_seq) {
        ++m_stats.duplicate_frames;
        if (Clock::now() >= deadline)
          return Got::timeout;  // a stream of duplicates does not extend the wait
        continue;
      }
      m_stats.lost_frames += frame.seq - m_rig_seq - 1;
      m_rig_seq = frame.seq;
      std::visit(
          [this](const auto& m) {
            if constexpr (requires { m.snapshot.held_z_m; })
              m_held_z_m = m.snapshot.held_z_m;
          },
          frame.message);
      return Got::frame;
    }
  }

  Got lose(const char* why) {
    m_lost = RigFault{RigFaultCode::communication, false,
                      std::string("PlateDriver: ") + why + " (" + m_link.transport().name() +
                          "); reconnect to continue"};
    m_link.transport().close();
    return Got::closed;
  }

  /// Processes whatever the rig sent while the host was busy elsewhere, for at most
  /// reply_timeout_ms however much it sends.
  void drain() {
    protocol::Frame frame;
    const auto until = Clock::now() + ms(m_params.reply_timeout_ms);
    while (Clock::now() < until && m_link.readable() && receive(frame, until) == Got::frame) {
    }
  }

  /// Sends a command and waits for its Ack or Nack, repeating it (same sequence number) on
  /// silence.
  Reply command(const protocol::Message& message) {
    Reply reply;
    if (m_lost) {
      reply.fault = *m_lost;
      return reply;
    }
    const std::uint32_t seq = ++m_seq;
    protocol::Frame frame;
    for (int attempt = 0; attempt <= m_params.retries; ++attempt) {
      if (attempt > 0)
        ++m_stats.retries;
      const auto deadline = Clock::now() + ms(m_params.reply_timeout_ms);
      if (m_link.send(message, seq, deadline) == IoStatus::closed)
        lose("the link to the rig failed while sending");
      while (!m_lost && receive(frame, deadline) == Got::frame) {
        if (const auto* a = std::get_if<protocol::Ack>(&frame.message);
            a != nullptr && a->command_seq == seq) {
          reply.kind = Reply::acked;
          return reply;
        }
        if (const auto* n = std::get_if<protocol::Nack>(&frame.message);
            n != nullptr && n->command_seq == seq) {
          reply.kind = Reply::refused;
          reply.nack = *n;
          return reply;
        }
        if (Clock::now() >= deadline)
          break;  // a stream of other frames does not extend the attempt
      }
      if (m_lost) {
        reply.fault = *m_lost;
        return reply;
      }
    }
    reply.fault = {RigFaultCode::timeout, true,
                   "PlateDriver: no reply to a command after " +
                       std::to_string(m_params.retries + 1) + " attempts of " +
                       std::to_string(m_params.reply_timeout_ms) + " ms"};
    return reply;
  }

  /// The outcome of run() for a failed or refused upload or Start: throws TrajectoryRejected with
  /// the rig's message if it refused the trajectory for its limits.
  RigStatus refused(const Reply& reply) const {
    if (reply.kind == Reply::refused && reply.nack.code == protocol::NackCode::limit_violation)
      throw TrajectoryRejected(std::string(reply.nack.detail.view()));
    return failure(reply, "run");
  }

  /// The RigFault of a failed or refused command.
  RigFault failure(const Reply& reply, const char* what) const {
    if (reply.kind == Reply::failed)
      return reply.fault;
    const protocol::Nack& n = reply.nack;
    if (auto latched = protocol::fault_of(n.snapshot, n.detail.view());
        latched && (n.code == protocol::NackCode::fault_latched ||
                    n.code == protocol::NackCode::not_recoverable))
      return *latched;
    const bool link_error = n.code == protocol::NackCode::checksum ||
                            n.code == protocol::NackCode::out_of_order ||
                            n.code == protocol::NackCode::bad_message;
    return {link_error ? RigFaultCode::communication : RigFaultCode::hardware, true,
            std::string("PlateDriver: the rig refused ") + what + " (" + to_string(n.code) +
                "): " + std::string(n.detail.view())};
  }

  RigStatus simple(const protocol::Message& message, const char* what) {
    if (m_lost)
      return *m_lost;
    drain();
    const Reply reply = command(message);
    if (reply.kind == Reply::acked)
      return {};
    return failure(reply, what);
  }

  /// Starts the run and receives its samples into `record` until the rig reports its end and
  /// every sample is in. The run's id is the Start's sequence number: the Start is repeated (the
  /// same frame, which the rig answers without starting again) every reply_timeout_ms until an
  /// Ack, a batch or a Status of the run shows that it started, and the batches that come before
  /// the Ack are kept. Samples still missing when the run has ended are asked for again with
  /// Resend every reply_timeout_ms, until `retries` + 1 rounds in a row bring none of them.
  RigStatus start_and_collect(const protocol::Start& start, StrokeRecord& record,
                              double duration_s) {
    using namespace protocol;
    const std::uint32_t run = ++m_seq;
    const auto expected = static_cast<std::uint32_t>(record.size());
    std::uint32_t have = 0;
    bool started = false, ended = false;
    int unanswered = 0;  // Starts, or rounds of Resends, sent since the rig last showed progress
    auto next_send = Clock::now();
    auto last_heard = next_send;
    const auto give_up = next_send + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(2.0 * duration_s + 1.0));
    Frame frame;
    for (;;) {
      if ((!started || ended) && Clock::now() >= next_send) {
        if (unanswered > m_params.retries) {
          if (started)
            return lost(expected - have, expected);
          return RigFault{RigFaultCode::timeout, true,
                          "PlateDriver: no sign of the run after " +
                              std::to_string(m_params.retries + 1) + " Starts, " +
                              std::to_string(m_params.reply_timeout_ms) + " ms apart"};
        }
        if (!started && unanswered > 0)
          ++m_stats.retries;
        ++unanswered;
        const auto deadline = Clock::now() + ms(m_params.reply_timeout_ms);
        if (!(started ? request_missing(run, deadline) : send_command(start, run, deadline)))
          return *m_lost;
        next_send = deadline;
      }
      const auto silent_at = last_heard + ms(m_params.silence_timeout_ms);
      const auto wake = !started || ended ? std::min({silent_at, give_up, next_send})
                                          : std::min(silent_at, give_up);
      const Got g = Clock::now() >= give_up ? Got::timeout  // however much the rig sends
                                            : receive(frame, wake);
      if (g == Got::closed)
        return *m_lost;
      if (g == Got::timeout) {
        if (Clock::now() < silent_at && Clock::now() < give_up)
          continue;             // time to send again
        (void)command(Stop{});  // bring the rig to rest if it still hears us
        return RigFault{RigFaultCode::timeout, true,
                        Clock::now() >= give_up
                            ? "PlateDriver: the run did not end within twice its duration"
                            : "PlateDriver: no frame from the rig for " +
                                  std::to_string(m_params.silence_timeout_ms) + " ms during a run"};
      }
      last_heard = Clock::now();
      if (const auto* n = std::get_if<Nack>(&frame.message); n != nullptr && n->command_seq == run)
        return refused({.kind = Reply::refused, .nack = *n});
      const auto* ack = std::get_if<Ack>(&frame.message);
      const auto* batch = std::get_if<SampleBatch>(&frame.message);
      const auto* status = std::get_if<Status>(&frame.message);
      if (!(ack != nullptr && ack->command_seq == run) &&
          !(batch != nullptr && batch->run_seq == run) &&
          !(status != nullptr && status->run_seq == run))
        continue;  // not about this run
      if (!started)
        unanswered = 0;
      started = true;
      if (batch != nullptr) {
        const std::uint32_t got = store(*batch, record);
        have += got;
        if (got > 0)
          unanswered = 0;
      } else if (status != nullptr) {
        if (auto fault = fault_of(status->snapshot, status->detail.view()))
          return *fault;
        if (!ended && status->snapshot.state != RigState::running) {
          ended = true;
          record.start_time_s = status->start_time_s;
          next_send = Clock::now();  // ask at once for what is missing
        }
      }
      if (ended && have == expected)
        return checked(record);
    }
  }

  /// Sends the command `message` with sequence number `seq`; false, with the link lost, if that
  /// fails.
  bool send_command(const protocol::Message& message, std::uint32_t seq,
                    Clock::time_point deadline) {
    if (m_link.send(message, seq, deadline) == IoStatus::closed)
      lose("the link to the rig failed while sending");
    return !m_lost;
  }

  /// Asks with one Resend for each range of samples of `run` still missing; false, with the link
  /// lost, if a send fails.
  bool request_missing(std::uint32_t run, Clock::time_point deadline) {
    const auto n = static_cast<std::uint32_t>(m_have.size());
    for (std::uint32_t first = 0; first < n;) {
      if (m_have[first]) {
        ++first;
        continue;
      }
      std::uint32_t end = first;
      while (end < n && !m_have[end])
        ++end;
      m_stats.requested_samples += end - first;
      if (!send_command(protocol::Resend{run, first, end - first}, ++m_seq, deadline))
        return false;
      first = end;
    }
    return true;
  }

  /// Stores the samples of `batch` that the record lacks; returns how many.
  std::uint32_t store(const protocol::SampleBatch& batch, StrokeRecord& record) {
    const auto expected = static_cast<std::uint32_t>(m_have.size());
    if (batch.count > expected - std::min(expected, batch.first_index))
      return 0;  // beyond the record
    std::uint32_t stored = 0;
    for (std::uint32_t k = 0; k < batch.count; ++k) {
      const std::uint32_t i = batch.first_index + k;
      if (m_have[i])
        continue;  // a repeat
      const protocol::Sample& s = batch.samples[k];
      const auto j = static_cast<Index>(i);
      record.z_command_m(j) = s.z_command_m;
      record.z_measured_m(j) = s.z_measured_m;
      record.x_rad(j) = s.x_rad;
      record.force_n(j) = s.force_n;
      m_have[i] = true;
      ++stored;
    }
    return stored;
  }

  /// The fault of a run whose `missing` samples of `expected` never came.
  RigFault lost(std::uint32_t missing, std::uint32_t expected) {
    m_stats.lost_samples += missing;
    return {RigFaultCode::communication, true,
            "PlateDriver: " + std::to_string(missing) + " of " + std::to_string(expected) +
                " samples lost on the link (" + std::to_string(m_params.retries + 1) +
                " rounds of Resend in a row brought none of them)"};
  }

  /// The outcome of a complete record: a hardware fault for its first implausible sample (NaN or
  /// infinite, or a heave beyond twice the travel limit), else ok.
  RigStatus checked(const StrokeRecord& record) const {
    const double travel = 2.0 * m_info.limits.max_abs_z_m;
    for (Index i = 0; i < record.size(); ++i) {
      const bool sane = std::isfinite(record.z_command_m(i)) &&
                        std::isfinite(record.z_measured_m(i)) && std::isfinite(record.x_rad(i)) &&
                        std::isfinite(record.force_n(i)) &&
                        std::abs(record.z_measured_m(i)) <= travel;
      if (!sane)
        return RigFault{RigFaultCode::hardware, true,
                        "PlateDriver: implausible sample " + std::to_string(i) +
                            " (z_measured_m = " + detail::to_text(record.z_measured_m(i)) +
                            ", x_rad = " + detail::to_text(record.x_rad(i)) +
                            ", force_n = " + detail::to_text(record.force_n(i)) + ")"};
    }
    return {};
  }

  PlateDriverParams m_params;
  RigLink m_link;
  RigInfo m_info{};
  std::uint32_t m_max_samples = 0;
  double m_held_z_m = 0.0;      // where the rig held the heave in its last snapshot
  std::uint32_t m_seq = 0;      // last host sequence number used
  std::uint32_t m_rig_seq = 0;  // last rig sequence number accepted
  Clock::time_point m_next_heartbeat{};
  std::optional<RigFault> m_lost;
  PlateDriverStats m_stats;
  std::vector<bool> m_have;  // which samples of the run in progress have come
};

static_assert(RigInterface<PlateDriver>);

}  // namespace wpg
