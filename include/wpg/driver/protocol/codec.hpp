/// @file
/// @brief The layout of every message on the wire, and whole frames: write_frame() and encode()
/// on the way out, parse_frame() on the way in (docs/protocol.md, sections 2 and 3).
///
/// A frame is `type u8 | seq u32 | payload | crc u16`, all little-endian, COBS-encoded and
/// terminated by 0x00. A payload whose layout the two sides disagree on is caught by
/// parse_frame()'s exact length check and by the version in Hello (kVersion), not by the CRC.
/// Every buffer is fixed, and nothing here allocates.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include <wpg/driver/protocol/checksums.hpp>
#include <wpg/driver/protocol/cobs.hpp>
#include <wpg/driver/protocol/messages.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg::protocol {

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
