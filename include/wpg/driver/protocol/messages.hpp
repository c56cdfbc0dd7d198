/// @file
/// @brief The messages of the rig protocol (docs/protocol.md, sections 2 and 3): the size limits,
/// the type bytes and codes, one struct per message, the Message variant and Frame. Their layout
/// on the wire is in codec.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <variant>

#include <wpg/rig/rig_interface.hpp>

namespace wpg::protocol {

/// Protocol version exchanged in Hello; both sides must agree exactly. Version 2 added Resend and
/// the rule that a rig acknowledges Start before it plays the run.
inline constexpr std::uint16_t kVersion = 2;
/// Bytes of type and sequence number before the payload.
inline constexpr std::size_t kHeaderSize = 5;
/// Bytes of CRC after the payload.
inline constexpr std::size_t kCrcSize = 2;
/// Largest payload of any message.
inline constexpr std::size_t kMaxPayload = 1000;
/// Largest decoded frame.
inline constexpr std::size_t kMaxFrame = kHeaderSize + kMaxPayload + kCrcSize;
/// Largest encoded frame including its 0x00 delimiter (COBS adds one byte per 254).
inline constexpr std::size_t kMaxEncoded = kMaxFrame + kMaxFrame / 254 + 2;
/// Setpoints per TrajectoryChunk.
inline constexpr std::size_t kMaxChunkSamples = 64;
/// Samples (of four doubles each) per SampleBatch.
inline constexpr std::size_t kMaxBatchSamples = 30;
/// Bytes of human-readable detail in Nack and Status.
inline constexpr std::size_t kMaxDetail = 240;
/// Most setpoints a rig accepts in one trajectory (8 MiB of doubles): the emulator never
/// allocates more, whatever a TrajectoryBegin claims.
inline constexpr std::uint32_t kMaxTrajectorySamples = 1u << 20;

/// Message types. Host to rig below 0x80, rig to host from 0x80.
enum class Type : std::uint8_t {
  hello = 0x01,
  trajectory_begin = 0x02,
  trajectory_chunk = 0x03,
  start = 0x04,
  stop = 0x05,
  emergency_stop = 0x06,
  clear_fault = 0x07,
  heartbeat = 0x08,
  resend = 0x09,
  hello_reply = 0x81,
  ack = 0x82,
  nack = 0x83,
  status = 0x84,
  sample_batch = 0x85,
};

/// State of the rig's controller.
enum class RigState : std::uint8_t {
  idle = 0,     ///< holding the heave, ready for an upload or a start
  running = 1,  ///< playing a trajectory
  fault = 2,    ///< stopped with a latched fault; only clear_fault, stop, e-stop, hello accepted
};

/// Why a command was refused.
enum class NackCode : std::uint8_t {
  bad_message = 1,    ///< unknown or malformed for this state
  busy = 2,           ///< the rig is running (only stop, e-stop, clear_fault, hello accepted); with
                      ///< command_seq 0, sent on connecting, it serves another host and hangs up
  fault_latched = 3,  ///< a fault is latched; clear it first (detail holds the fault)
  no_trajectory = 4,  ///< start without a complete upload, or a chunk without a begin
  checksum = 5,       ///< the uploaded trajectory's CRC-32 does not match
  limit_violation = 6,  ///< the trajectory or request breaks the rig's limits (detail says how)
  too_large = 7,        ///< a trajectory of 0 setpoints, or more than max_trajectory_samples
  out_of_order = 8,     ///< a chunk does not continue the upload
  not_recoverable = 9,  ///< clear_fault refused: the fault needs a person
};

constexpr const char* to_string(NackCode code) noexcept {
  switch (code) {
    case NackCode::bad_message:
      return "bad_message";
    case NackCode::busy:
      return "busy";
    case NackCode::fault_latched:
      return "fault_latched";
    case NackCode::no_trajectory:
      return "no_trajectory";
    case NackCode::checksum:
      return "checksum";
    case NackCode::limit_violation:
      return "limit_violation";
    case NackCode::too_large:
      return "too_large";
    case NackCode::out_of_order:
      return "out_of_order";
    case NackCode::not_recoverable:
      return "not_recoverable";
  }
  return "unknown";
}

/// Up to kMaxDetail bytes of text, stored inline.
struct Detail {
  std::uint8_t size = 0;
  std::array<char, kMaxDetail> text{};

  /// Copies `s`, cut to kMaxDetail bytes.
  void assign(std::string_view s) noexcept {
    size = static_cast<std::uint8_t>(std::min(s.size(), kMaxDetail));
    std::memcpy(text.data(), s.data(), size);
  }
  /// The text, cut to kMaxDetail bytes (as it is sent) should `size` have been set beyond.
  std::string_view view() const noexcept {
    return {text.data(), std::min<std::size_t>(size, kMaxDetail)};
  }
  friend bool operator==(const Detail& a, const Detail& b) noexcept { return a.view() == b.view(); }
};

/// The rig's state in every Ack, Nack and Status. fault_code is 0 for none, else a RigFaultCode
/// plus one.
struct Snapshot {
  RigState state = RigState::idle;
  std::uint8_t fault_code = 0;
  bool recoverable = false;
  /// Where the rig holds the heave now [m]: the next trajectory must start within reach of it.
  double held_z_m = 0.0;
  friend bool operator==(const Snapshot&, const Snapshot&) = default;
};

struct Hello {
  std::uint16_t version = kVersion;
  /// The rig stops a run and latches a communication fault after this long without a frame from
  /// the host [ms].
  std::uint16_t watchdog_ms = 200;
  /// Echoed in HelloReply, so that the host ignores anything sent before it connected.
  std::uint32_t nonce = 0;
  friend bool operator==(const Hello&, const Hello&) = default;
};
struct TrajectoryBegin {
  double period_s = 1.0;
  std::uint32_t samples = 0;
  /// CRC-32 of the setpoints as little-endian IEEE-754 doubles.
  std::uint32_t crc32 = 0;
  friend bool operator==(const TrajectoryBegin&, const TrajectoryBegin&) = default;
};
struct TrajectoryChunk {
  std::uint32_t offset = 0;
  /// Setpoints used, 1 to kMaxChunkSamples (a chunk with another count cannot be encoded).
  std::uint8_t count = 0;
  std::array<double, kMaxChunkSamples> setpoints_m{};
  /// Equal counts and bit-identical used setpoints (at most kMaxChunkSamples compared).
  friend bool operator==(const TrajectoryChunk& a, const TrajectoryChunk& b) noexcept {
    const std::size_t n = std::min<std::size_t>(a.count, kMaxChunkSamples);
    return a.offset == b.offset && a.count == b.count &&
           std::memcmp(a.setpoints_m.data(), b.setpoints_m.data(), n * sizeof(double)) == 0;
  }
};
struct Start {
  std::int32_t settling_periods = 0;
  std::int32_t periods = 1;
  friend bool operator==(const Start&, const Start&) = default;
};
struct Stop {
  friend bool operator==(const Stop&, const Stop&) = default;
};
struct EmergencyStop {
  friend bool operator==(const EmergencyStop&, const EmergencyStop&) = default;
};
struct ClearFault {
  friend bool operator==(const ClearFault&, const ClearFault&) = default;
};
struct Heartbeat {
  friend bool operator==(const Heartbeat&, const Heartbeat&) = default;
};
/// Asks the rig to send again the samples [first_index, first_index + count) of the run
/// `run_seq`, as SampleBatches. Never acknowledged: the batches are the answer, and the rig sends
/// only what it has recorded of that run.
struct Resend {
  std::uint32_t run_seq = 0;
  std::uint32_t first_index = 0;
  std::uint32_t count = 0;
  friend bool operator==(const Resend&, const Resend&) = default;
};
struct HelloReply {
  std::uint16_t version = kVersion;
  std::uint32_t nonce = 0;
  RigInfo info{};
  std::uint32_t max_trajectory_samples = kMaxTrajectorySamples;
  Snapshot snapshot{};
  friend bool operator==(const HelloReply&, const HelloReply&) = default;
};
struct Ack {
  /// Sequence number of the command acknowledged.
  std::uint32_t command_seq = 0;
  Snapshot snapshot{};
  friend bool operator==(const Ack&, const Ack&) = default;
};
struct Nack {
  std::uint32_t command_seq = 0;
  NackCode code = NackCode::bad_message;
  Snapshot snapshot{};
  Detail detail{};
  friend bool operator==(const Nack&, const Nack&) = default;
};
/// The rig's heartbeat: sent periodically and on every change of state.
struct Status {
  Snapshot snapshot{};
  /// Sequence number of the Start of the current or last run (0 before the first).
  std::uint32_t run_seq = 0;
  /// Samples of the run recorded so far; all of them once state is idle again with no fault.
  std::uint32_t recorded_samples = 0;
  /// Rig time of the first recorded sample [s].
  double start_time_s = 0.0;
  /// Text of the latched fault, if any.
  Detail detail{};
  friend bool operator==(const Status&, const Status&) = default;
};
/// One recorded sample.
struct Sample {
  double z_command_m = 0.0;
  double z_measured_m = 0.0;
  double x_rad = 0.0;
  double force_n = 0.0;
};
struct SampleBatch {
  std::uint32_t run_seq = 0;
  /// Index of samples[0] among the run's recorded samples.
  std::uint32_t first_index = 0;
  /// Samples used, 1 to kMaxBatchSamples (a batch with another count cannot be encoded).
  std::uint8_t count = 0;
  std::array<Sample, kMaxBatchSamples> samples{};
  /// Equal counts and bit-identical used samples (at most kMaxBatchSamples compared).
  friend bool operator==(const SampleBatch& a, const SampleBatch& b) noexcept {
    const std::size_t n = std::min<std::size_t>(a.count, kMaxBatchSamples);
    return a.run_seq == b.run_seq && a.first_index == b.first_index && a.count == b.count &&
           std::memcmp(a.samples.data(), b.samples.data(), n * sizeof(Sample)) == 0;
  }
};

using Message =
    std::variant<Hello, TrajectoryBegin, TrajectoryChunk, Start, Stop, EmergencyStop, ClearFault,
                 Heartbeat, Resend, HelloReply, Ack, Nack, Status, SampleBatch>;

/// The type byte of a message.
inline Type type_of(const Message& m) noexcept {
  static constexpr Type kTypes[] = {Type::hello,
                                    Type::trajectory_begin,
                                    Type::trajectory_chunk,
                                    Type::start,
                                    Type::stop,
                                    Type::emergency_stop,
                                    Type::clear_fault,
                                    Type::heartbeat,
                                    Type::resend,
                                    Type::hello_reply,
                                    Type::ack,
                                    Type::nack,
                                    Type::status,
                                    Type::sample_batch};
  return kTypes[m.index()];
}

/// True for the host's commands, which are acknowledged, retried and deduplicated (not Hello,
/// which has its own reply, nor Heartbeat and Resend, which are never acknowledged).
inline bool is_command(Type t) noexcept {
  return t >= Type::trajectory_begin && t <= Type::clear_fault;
}

/// A frame: the sender's sequence number and the message.
struct Frame {
  std::uint32_t seq = 0;
  Message message{};
};

}  // namespace wpg::protocol
