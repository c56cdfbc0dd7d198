/// @file
/// @brief The wire protocol between PlateDriver and a plate controller (docs/protocol.md).
///
/// A frame is `type u8 | seq u32 | payload | crc u16`, all little-endian, COBS-encoded and
/// terminated by 0x00, so that a receiver resynchronises at the next delimiter after garbage. The
/// CRC is CRC-16/MCRF4XX over type, seq and payload, followed (as in MAVLink) by a per-type extra
/// byte that binds the CRC to the type byte. A payload whose layout the two sides disagree on is
/// caught by parse_frame()'s exact length check and by the version in Hello (kVersion), not by the
/// CRC. Every size is bounded by a constant below, every buffer is fixed, and nothing here
/// allocates.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string_view>
#include <variant>

#include <wpg/rig/rig_interface.hpp>

namespace wpg::protocol {

/// Protocol version exchanged in Hello; both sides must agree exactly.
inline constexpr std::uint16_t kVersion = 1;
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
  bad_message = 1,      ///< unknown or malformed for this state
  busy = 2,             ///< the rig is running; only stop, e-stop, clear_fault, hello accepted
  fault_latched = 3,    ///< a fault is latched; clear it first (detail holds the fault)
  no_trajectory = 4,    ///< start without a complete upload, or a chunk without a begin
  checksum = 5,         ///< the uploaded trajectory's CRC-32 does not match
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
struct HelloReply {
  std::uint16_t version = kVersion;
  std::uint32_t nonce = 0;
  RigInfo info{};
  std::uint32_t max_trajectory_samples = kMaxTrajectorySamples;
  Snapshot snapshot{};
  friend bool operator==(const HelloReply& a, const HelloReply& b) noexcept {
    const RigLimits &la = a.info.limits, &lb = b.info.limits;
    return a.version == b.version && a.nonce == b.nonce &&
           a.info.sample_rate_hz == b.info.sample_rate_hz &&
           a.info.plate_mass_kg == b.info.plate_mass_kg &&
           a.info.lever_radius_m == b.info.lever_radius_m && la.max_abs_z_m == lb.max_abs_z_m &&
           la.max_abs_velocity_m_s == lb.max_abs_velocity_m_s &&
           la.max_abs_acceleration_m_s2 == lb.max_abs_acceleration_m_s2 &&
           la.min_period_s == lb.min_period_s && la.max_period_s == lb.max_period_s &&
           la.max_periods == lb.max_periods &&
           a.max_trajectory_samples == b.max_trajectory_samples && a.snapshot == b.snapshot;
  }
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
  /// Samples the run records; complete once state is idle again with no fault.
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

using Message = std::variant<Hello, TrajectoryBegin, TrajectoryChunk, Start, Stop, EmergencyStop,
                             ClearFault, Heartbeat, HelloReply, Ack, Nack, Status, SampleBatch>;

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
                                    Type::hello_reply,
                                    Type::ack,
                                    Type::nack,
                                    Type::status,
                                    Type::sample_batch};
  return kTypes[m.index()];
}

/// True for the host's commands, which are acknowledged, retried and deduplicated (not Hello,
/// which has its own reply, nor Heartbeat, which is never answered).
inline bool is_command(Type t) noexcept {
  return t >= Type::trajectory_begin && t <= Type::clear_fault;
}

/// A frame: the sender's sequence number and the message.
struct Frame {
  std::uint32_t seq = 0;
  Message message{};
};

// --------------------------------------------------------------------------------------------
// Checksums.

/// CRC-16/MCRF4XX (poly 0x1021 reflected, init 0xFFFF, no final xor), one byte at a time: the
/// X.25 accumulation of MAVLink.
constexpr std::uint16_t crc16_accumulate(std::uint8_t byte, std::uint16_t crc) noexcept {
  std::uint8_t t = static_cast<std::uint8_t>(byte ^ (crc & 0xFF));
  t = static_cast<std::uint8_t>(t ^ (t << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4));
}

/// CRC-16/MCRF4XX of `data`, continuing from `crc`.
constexpr std::uint16_t crc16_mcrf4xx(std::span<const std::uint8_t> data,
                                      std::uint16_t crc = 0xFFFF) noexcept {
  for (std::uint8_t b : data)
    crc = crc16_accumulate(b, crc);
  return crc;
}

/// CRC-32 (IEEE 802.3, reflected poly 0xEDB88320, init and final xor 0xFFFFFFFF) of `data`,
/// continuing from a previous result `crc` (0 to start).
constexpr std::uint32_t crc32(std::span<const std::uint8_t> data, std::uint32_t crc = 0) noexcept {
  crc = ~crc;
  for (std::uint8_t b : data) {
    crc ^= b;
    for (int k = 0; k < 8; ++k)
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

/// CRC-32 of doubles as they travel: little-endian IEEE-754.
inline std::uint32_t crc32_of(std::span<const double> values) noexcept {
  std::uint32_t crc = 0;
  for (double v : values) {
    std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
    std::array<std::uint8_t, 8> bytes{};
    for (auto& b : bytes) {
      b = static_cast<std::uint8_t>(bits & 0xFF);
      bits >>= 8;
    }
    crc = crc32(bytes, crc);
  }
  return crc;
}

/// The per-type extra byte folded into every frame's CRC (as in MAVLink): a fixed function of the
/// type byte alone, so it binds the CRC to the type. It does not encode a payload's layout: a
/// layout mismatch is caught by parse_frame()'s exact length check and by kVersion in Hello.
constexpr std::uint8_t crc_extra(Type t) noexcept {
  return static_cast<std::uint8_t>(static_cast<std::uint8_t>(t) * 37u + 11u);
}

// --------------------------------------------------------------------------------------------
// COBS.

/// COBS-encodes `in` into `out` and appends the 0x00 delimiter. Returns the bytes written, or 0 if
/// `out` is too small (it needs in.size() + in.size() / 254 + 2 bytes).
inline std::size_t cobs_encode(std::span<const std::uint8_t> in,
                               std::span<std::uint8_t> out) noexcept {
  if (out.size() < in.size() + in.size() / 254 + 2)
    return 0;
  std::size_t code_at = 0, w = 1;
  std::uint8_t code = 1;
  for (std::uint8_t b : in) {
    if (b != 0) {
      out[w++] = b;
      ++code;
    }
    if (b == 0 || code == 0xFF) {
      out[code_at] = code;
      code_at = w++;
      code = 1;
    }
  }
  out[code_at] = code;
  out[w++] = 0x00;
  return w;
}

/// Decodes one COBS block `in` (without its delimiter) into `out`. Returns the decoded size, or
/// nullopt if `in` is malformed (a zero byte, a code running past the end) or `out` too small.
inline std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                              std::span<std::uint8_t> out) noexcept {
  std::size_t r = 0, w = 0;
  while (r < in.size()) {
    const std::uint8_t code = in[r++];
    if (code == 0 || r + code - 1 > in.size())
      return std::nullopt;
    for (std::uint8_t k = 1; k < code; ++k) {
      if (in[r] == 0 || w == out.size())
        return std::nullopt;
      out[w++] = in[r++];
    }
    if (code != 0xFF && r < in.size()) {
      if (w == out.size())
        return std::nullopt;
      out[w++] = 0;
    }
  }
  return w;
}

// --------------------------------------------------------------------------------------------
// Message layout.

namespace wire {

/// Appends little-endian fields to a fixed buffer; `ok` turns false on overflow or invalidate().
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) noexcept : m_out(out) {}
  void u8(std::uint8_t v) noexcept { put(v, 1); }
  void u16(std::uint16_t v) noexcept { put(v, 2); }
  void u32(std::uint32_t v) noexcept { put(v, 4); }
  void i32(std::int32_t v) noexcept { put(static_cast<std::uint32_t>(v), 4); }
  void f64(double v) noexcept { put(std::bit_cast<std::uint64_t>(v), 8); }
  void text(const Detail& d) noexcept {
    const std::size_t n = std::min<std::size_t>(d.size, kMaxDetail);
    u8(static_cast<std::uint8_t>(n));
    for (std::size_t i = 0; i < n; ++i)
      u8(static_cast<std::uint8_t>(d.text[i]));
  }
  std::size_t size() const noexcept { return m_at; }
  bool ok() const noexcept { return m_ok; }
  /// Marks the output unusable: the message breaks a limit of the protocol.
  void invalidate() noexcept { m_ok = false; }

 private:
  void put(std::uint64_t v, std::size_t bytes) noexcept {
    if (m_at + bytes > m_out.size()) {
      m_ok = false;
      return;
    }
    for (std::size_t i = 0; i < bytes; ++i, v >>= 8)
      m_out[m_at++] = static_cast<std::uint8_t>(v & 0xFF);
  }
  std::span<std::uint8_t> m_out;
  std::size_t m_at = 0;
  bool m_ok = true;
};

/// Reads little-endian fields; `ok` turns false (and reads yield 0) past the end.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) noexcept : m_in(in) {}
  std::uint8_t u8() noexcept { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(get(4)); }
  std::int32_t i32() noexcept { return static_cast<std::int32_t>(u32()); }
  double f64() noexcept { return std::bit_cast<double>(get(8)); }
  bool flag() noexcept {
    const std::uint8_t v = u8();
    if (v > 1)
      m_ok = false;
    return v == 1;
  }
  void text(Detail& d) noexcept {
    const std::uint8_t n = u8();
    if (n > kMaxDetail || n > remaining()) {
      m_ok = false;
      return;
    }
    d.size = n;
    for (std::size_t i = 0; i < n; ++i)
      d.text[i] = static_cast<char>(u8());
  }
  std::size_t remaining() const noexcept { return m_in.size() - m_at; }
  bool ok() const noexcept { return m_ok; }
  void invalidate() noexcept { m_ok = false; }

 private:
  std::uint64_t get(std::size_t bytes) noexcept {
    if (m_at + bytes > m_in.size()) {
      m_ok = false;
      m_at = m_in.size();
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i)
      v |= static_cast<std::uint64_t>(m_in[m_at++]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> m_in;
  std::size_t m_at = 0;
  bool m_ok = true;
};

inline void put(Writer& w, const Snapshot& s) noexcept {
  w.u8(static_cast<std::uint8_t>(s.state));
  w.u8(s.fault_code);
  w.u8(s.recoverable ? 1 : 0);
  w.f64(s.held_z_m);
}
inline void get(Reader& r, Snapshot& s) noexcept {
  const std::uint8_t state = r.u8();
  if (state > static_cast<std::uint8_t>(RigState::fault))
    r.invalidate();
  s.state = static_cast<RigState>(state);
  s.fault_code = r.u8();
  if (s.fault_code > static_cast<std::uint8_t>(RigFaultCode::hardware) + 1)
    r.invalidate();
  s.recoverable = r.flag();
  s.held_z_m = r.f64();
}

inline void put(Writer& w, const Hello& m) noexcept {
  w.u16(m.version);
  w.u16(m.watchdog_ms);
  w.u32(m.nonce);
}
inline void get(Reader& r, Hello& m) noexcept {
  m.version = r.u16();
  m.watchdog_ms = r.u16();
  m.nonce = r.u32();
}
inline void put(Writer& w, const TrajectoryBegin& m) noexcept {
  w.f64(m.period_s);
  w.u32(m.samples);
  w.u32(m.crc32);
}
inline void get(Reader& r, TrajectoryBegin& m) noexcept {
  m.period_s = r.f64();
  m.samples = r.u32();
  m.crc32 = r.u32();
}
inline void put(Writer& w, const TrajectoryChunk& m) noexcept {
  if (m.count == 0 || m.count > kMaxChunkSamples) {  // get() would reject it
    w.invalidate();
    return;
  }
  w.u32(m.offset);
  w.u8(m.count);
  for (std::size_t i = 0; i < m.count; ++i)
    w.f64(m.setpoints_m[i]);
}
inline void get(Reader& r, TrajectoryChunk& m) noexcept {
  m.offset = r.u32();
  m.count = r.u8();
  if (m.count == 0 || m.count > kMaxChunkSamples || r.remaining() != m.count * 8u) {
    r.invalidate();
    return;
  }
  for (std::size_t i = 0; i < m.count; ++i)
    m.setpoints_m[i] = r.f64();
}
inline void put(Writer& w, const Start& m) noexcept {
  w.i32(m.settling_periods);
  w.i32(m.periods);
}
inline void get(Reader& r, Start& m) noexcept {
  m.settling_periods = r.i32();
  m.periods = r.i32();
}
inline void put(Writer&, const Stop&) noexcept {}
inline void get(Reader&, Stop&) noexcept {}
inline void put(Writer&, const EmergencyStop&) noexcept {}
inline void get(Reader&, EmergencyStop&) noexcept {}
inline void put(Writer&, const ClearFault&) noexcept {}
inline void get(Reader&, ClearFault&) noexcept {}
inline void put(Writer&, const Heartbeat&) noexcept {}
inline void get(Reader&, Heartbeat&) noexcept {}
inline void put(Writer& w, const HelloReply& m) noexcept {
  w.u16(m.version);
  w.u32(m.nonce);
  w.f64(m.info.sample_rate_hz);
  w.f64(m.info.plate_mass_kg);
  w.f64(m.info.lever_radius_m);
  w.f64(m.info.limits.max_abs_z_m);
  w.f64(m.info.limits.max_abs_velocity_m_s);
  w.f64(m.info.limits.max_abs_acceleration_m_s2);
  w.f64(m.info.limits.min_period_s);
  w.f64(m.info.limits.max_period_s);
  w.i32(m.info.limits.max_periods);
  w.u32(m.max_trajectory_samples);
  put(w, m.snapshot);
}
inline void get(Reader& r, HelloReply& m) noexcept {
  m.version = r.u16();
  m.nonce = r.u32();
  m.info.sample_rate_hz = r.f64();
  m.info.plate_mass_kg = r.f64();
  m.info.lever_radius_m = r.f64();
  m.info.limits.max_abs_z_m = r.f64();
  m.info.limits.max_abs_velocity_m_s = r.f64();
  m.info.limits.max_abs_acceleration_m_s2 = r.f64();
  m.info.limits.min_period_s = r.f64();
  m.info.limits.max_period_s = r.f64();
  m.info.limits.max_periods = r.i32();
  m.max_trajectory_samples = r.u32();
  if (m.max_trajectory_samples > kMaxTrajectorySamples)
    r.invalidate();
  get(r, m.snapshot);
}
inline void put(Writer& w, const Ack& m) noexcept {
  w.u32(m.command_seq);
  put(w, m.snapshot);
}
inline void get(Reader& r, Ack& m) noexcept {
  m.command_seq = r.u32();
  get(r, m.snapshot);
}
inline void put(Writer& w, const Nack& m) noexcept {
  w.u32(m.command_seq);
  w.u8(static_cast<std::uint8_t>(m.code));
  put(w, m.snapshot);
  w.text(m.detail);
}
inline void get(Reader& r, Nack& m) noexcept {
  m.command_seq = r.u32();
  const std::uint8_t code = r.u8();
  if (code < 1 || code > static_cast<std::uint8_t>(NackCode::not_recoverable))
    r.invalidate();
  m.code = static_cast<NackCode>(code);
  get(r, m.snapshot);
  r.text(m.detail);
}
inline void put(Writer& w, const Status& m) noexcept {
  put(w, m.snapshot);
  w.u32(m.run_seq);
  w.u32(m.recorded_samples);
  w.f64(m.start_time_s);
  w.text(m.detail);
}
inline void get(Reader& r, Status& m) noexcept {
  get(r, m.snapshot);
  m.run_seq = r.u32();
  m.recorded_samples = r.u32();
  m.start_time_s = r.f64();
  r.text(m.detail);
}
inline void put(Writer& w, const SampleBatch& m) noexcept {
  if (m.count == 0 || m.count > kMaxBatchSamples) {  // get() would reject it
    w.invalidate();
    return;
  }
  w.u32(m.run_seq);
  w.u32(m.first_index);
  w.u8(m.count);
  for (std::size_t i = 0; i < m.count; ++i) {
    const Sample& s = m.samples[i];
    w.f64(s.z_command_m);
    w.f64(s.z_measured_m);
    w.f64(s.x_rad);
    w.f64(s.force_n);
  }
}
inline void get(Reader& r, SampleBatch& m) noexcept {
  m.run_seq = r.u32();
  m.first_index = r.u32();
  m.count = r.u8();
  if (m.count == 0 || m.count > kMaxBatchSamples || r.remaining() != m.count * 32u) {
    r.invalidate();
    return;
  }
  for (std::size_t i = 0; i < m.count; ++i) {
    Sample& s = m.samples[i];
    s.z_command_m = r.f64();
    s.z_measured_m = r.f64();
    s.x_rad = r.f64();
    s.force_n = r.f64();
  }
}

/// Default-constructs the alternative of `message` for type byte `t`; false if unknown.
inline bool emplace_type(std::uint8_t t, Message& message) noexcept {
  switch (static_cast<Type>(t)) {
    case Type::hello:
      message.emplace<Hello>();
      return true;
    case Type::trajectory_begin:
      message.emplace<TrajectoryBegin>();
      return true;
    case Type::trajectory_chunk:
      message.emplace<TrajectoryChunk>();
      return true;
    case Type::start:
      message.emplace<Start>();
      return true;
    case Type::stop:
      message.emplace<Stop>();
      return true;
    case Type::emergency_stop:
      message.emplace<EmergencyStop>();
      return true;
    case Type::clear_fault:
      message.emplace<ClearFault>();
      return true;
    case Type::heartbeat:
      message.emplace<Heartbeat>();
      return true;
    case Type::hello_reply:
      message.emplace<HelloReply>();
      return true;
    case Type::ack:
      message.emplace<Ack>();
      return true;
    case Type::nack:
      message.emplace<Nack>();
      return true;
    case Type::status:
      message.emplace<Status>();
      return true;
    case Type::sample_batch:
      message.emplace<SampleBatch>();
      return true;
  }
  return false;
}

}  // namespace wire

/// Why a decoded frame was rejected.
enum class ParseError : std::uint8_t {
  too_short,     ///< fewer bytes than header and CRC
  too_long,      ///< more than kMaxFrame bytes
  crc,           ///< the CRC does not match
  unknown_type,  ///< the type byte names no message
  bad_payload,   ///< wrong length, a count or field beyond its limit
};

/// Writes the decoded frame (header, payload, CRC) of `message` with sequence number `seq` into
/// `out` (kMaxFrame bytes suffice). Returns its size, or 0 if `message` has no valid frame: a
/// TrajectoryChunk or SampleBatch whose count is 0 or above kMaxChunkSamples or
/// kMaxBatchSamples, which the peer's parse_frame() would reject.
inline std::size_t write_frame(const Message& message, std::uint32_t seq,
                               std::span<std::uint8_t, kMaxFrame> out) noexcept {
  wire::Writer w(out.first(kMaxFrame - kCrcSize));
  const Type t = type_of(message);
  w.u8(static_cast<std::uint8_t>(t));
  w.u32(seq);
  std::visit([&](const auto& m) { wire::put(w, m); }, message);
  if (!w.ok())
    return 0;
  std::uint16_t crc = crc16_mcrf4xx(out.first(w.size()));
  crc = crc16_accumulate(crc_extra(t), crc);
  const std::size_t n = w.size();
  out[n] = static_cast<std::uint8_t>(crc & 0xFF);
  out[n + 1] = static_cast<std::uint8_t>(crc >> 8);
  return n + kCrcSize;
}

/// Writes `message` as a complete wire frame (COBS plus delimiter) into `out`. Returns its size,
/// or 0 (nothing to send) if write_frame() refuses the message.
inline std::size_t encode(const Message& message, std::uint32_t seq,
                          std::span<std::uint8_t, kMaxEncoded> out) noexcept {
  std::array<std::uint8_t, kMaxFrame> raw;
  const std::size_t n = write_frame(message, seq, raw);
  if (n == 0)
    return 0;
  return cobs_encode(std::span<const std::uint8_t>(raw).first(n), out);
}

/// Parses a decoded frame into `frame`; returns nullopt on success, else the reason.
inline std::optional<ParseError> parse_frame(std::span<const std::uint8_t> raw,
                                             Frame& frame) noexcept {
  if (raw.size() < kHeaderSize + kCrcSize)
    return ParseError::too_short;
  if (raw.size() > kMaxFrame)
    return ParseError::too_long;
  const std::size_t body = raw.size() - kCrcSize;
  const std::uint8_t type = raw[0];
  std::uint16_t crc = crc16_mcrf4xx(raw.first(body));
  crc = crc16_accumulate(crc_extra(static_cast<Type>(type)), crc);
  const auto sent = static_cast<std::uint16_t>(raw[body] | (raw[body + 1] << 8));
  if (crc != sent)
    return ParseError::crc;
  if (!wire::emplace_type(type, frame.message))
    return ParseError::unknown_type;
  wire::Reader r(raw.subspan(1, body - 1));
  frame.seq = r.u32();
  std::visit([&](auto& m) { wire::get(r, m); }, frame.message);
  if (!r.ok() || r.remaining() != 0)
    return ParseError::bad_payload;
  return std::nullopt;
}

/// Splits a byte stream into frames at 0x00 delimiters. Bytes beyond kMaxEncoded without a
/// delimiter are discarded up to the next one, so garbage costs a fixed buffer and nothing else.
class FrameDecoder {
 public:
  /// Feeds one byte. Returns the decoded frame (valid until the next call) when `byte` completes
  /// a well-formed COBS block, else an empty span.
  std::span<const std::uint8_t> push(std::uint8_t byte) noexcept {
    if (byte != 0x00) {
      if (m_size < m_encoded.size())
        m_encoded[m_size++] = byte;
      else
        m_overflow = true;
      return {};
    }
    const std::size_t n = m_size;
    const bool overflow = m_overflow;
    m_size = 0;
    m_overflow = false;
    if (n == 0)
      return {};
    if (overflow) {
      ++m_discarded;
      return {};
    }
    const auto decoded = cobs_decode(std::span<const std::uint8_t>(m_encoded).first(n), m_decoded);
    if (!decoded || *decoded == 0) {
      ++m_discarded;
      return {};
    }
    return std::span<const std::uint8_t>(m_decoded).first(*decoded);
  }

  /// Blocks dropped as oversized or malformed COBS.
  std::uint64_t discarded() const noexcept { return m_discarded; }

 private:
  std::array<std::uint8_t, kMaxEncoded> m_encoded{};
  std::array<std::uint8_t, kMaxFrame> m_decoded{};
  std::size_t m_size = 0;
  bool m_overflow = false;
  std::uint64_t m_discarded = 0;
};

/// A Snapshot's fault as a RigFault, or nullopt if none is latched.
inline std::optional<RigFault> fault_of(const Snapshot& s, std::string_view detail_text) {
  if (s.fault_code == 0)
    return std::nullopt;
  return RigFault{static_cast<RigFaultCode>(s.fault_code - 1), s.recoverable,
                  std::string(detail_text)};
}

/// The wire code of a RigFaultCode.
constexpr std::uint8_t wire_code(RigFaultCode code) noexcept {
  return static_cast<std::uint8_t>(static_cast<std::uint8_t>(code) + 1);
}

}  // namespace wpg::protocol
