/// @file
/// @brief The layout of every message on the wire, and whole frames: write_frame() and encode()
/// on the way out, parse_frame() on the way in (docs/protocol.md, sections 2 and 3).
///
/// Each message's layout is written once, as a field list (`wire::fields`) that the Writer walks
/// to encode and the Reader walks to decode, so the two sides of one build cannot disagree.
/// tests/test_protocol.cpp checks the lists against the specification's sizes and bytes.
///
/// A frame is `type u8 | seq u32 | payload | crc u16`, all little-endian, COBS-encoded and
/// terminated by 0x00. A payload whose layout the two sides disagree on is caught by
/// parse_frame()'s exact length check and by the version in Hello (kVersion), not by the CRC.
/// Every buffer is fixed, and nothing here allocates.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include <wpg/driver/protocol/checksums.hpp>
#include <wpg/driver/protocol/cobs.hpp>
#include <wpg/driver/protocol/messages.hpp>
#include <wpg/rig/rig_interface.hpp>

namespace wpg::protocol {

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

namespace wire {

/// The types a field travels as, little-endian in their own size: u8, u16, u32, i32 and f64
/// (IEEE-754 binary64, bit for bit).
template <class T>
concept Scalar = std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::uint16_t> ||
    std::is_same_v<T, std::uint32_t> || std::is_same_v<T, std::int32_t> ||
    std::is_same_v<T, double>;

/// The unsigned integer of the size of `T` (a Scalar, or an enum over an unsigned one).
template <class T>
using Bits = std::conditional_t<
    sizeof(T) == 1, std::uint8_t,
    std::conditional_t<sizeof(T) == 2, std::uint16_t,
                       std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;

/// Appends little-endian fields to a fixed buffer; `ok` turns false on overflow or on a count it
/// cannot write. It walks the field lists below (`fields`) with the message as `const M&`.
class Writer {
 public:
  static constexpr bool kReads = false;

  explicit Writer(std::span<std::uint8_t> out) noexcept : m_out(out) {}
  template <Scalar T>
  void scalar(T v) noexcept {
    put(std::bit_cast<Bits<T>>(v), sizeof(T));
  }
  /// A bool as a u8, 0 or 1.
  void flag(bool v) noexcept { put(v ? 1 : 0, 1); }
  /// An unsigned field or an enum that the Reader accepts only in [lo, hi]. It is written as it
  /// is: the receiver checks it, and a test can send a value out of range to see it refused.
  template <class T>
  void bounded(T v, T /*lo*/, T /*hi*/) noexcept {
    put(static_cast<Bits<T>>(v), sizeof(T));
  }
  /// The count of the entries that follow, 1 to `max`. Another count cannot be written, since the
  /// Reader would reject it: the message is refused, and false returned to skip the entries.
  bool count(std::uint8_t n, std::size_t max) noexcept {
    if (n == 0 || n > max)
      m_ok = false;
    else
      put(n, 1);
    return m_ok;
  }
  /// `detail_len u8` and the text, cut to kMaxDetail bytes.
  void text(const Detail& d) noexcept {
    const std::string_view s = d.view();
    put(s.size(), 1);
    for (char c : s)
      put(static_cast<std::uint8_t>(c), 1);
  }
  std::size_t size() const noexcept { return m_at; }
  bool ok() const noexcept { return m_ok; }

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

/// Reads little-endian fields into the message it walks (`fields`, with the message as `M&`);
/// `ok` turns false past the end (reads then yield 0) or on a value out of its range.
class Reader {
 public:
  static constexpr bool kReads = true;

  explicit Reader(std::span<const std::uint8_t> in) noexcept : m_in(in) {}
  template <Scalar T>
  void scalar(T& v) noexcept {
    v = std::bit_cast<T>(static_cast<Bits<T>>(get(sizeof(T))));
  }
  /// A u8 that must be 0 or 1.
  void flag(bool& v) noexcept {
    const std::uint64_t b = get(1);
    if (b > 1)
      m_ok = false;
    v = b == 1;
  }
  /// An unsigned field or an enum whose valid values are [lo, hi].
  template <class T>
  void bounded(T& v, T lo, T hi) noexcept {
    v = static_cast<T>(get(sizeof(T)));
    if (v < lo || v > hi)
      m_ok = false;
  }
  /// The count of the entries that follow; false, with the frame rejected, unless it is 1 to
  /// `max`. It guards the array the entries are read into.
  bool count(std::uint8_t& n, std::size_t max) noexcept {
    n = static_cast<std::uint8_t>(get(1));
    if (n == 0 || n > max)
      m_ok = false;
    return m_ok;
  }
  /// `detail_len u8` and the text; a length beyond kMaxDetail or the bytes left rejects it.
  void text(Detail& d) noexcept {
    const auto n = static_cast<std::uint8_t>(get(1));
    if (n > kMaxDetail || n > remaining()) {
      m_ok = false;
      return;
    }
    d.size = n;
    for (std::size_t i = 0; i < n; ++i)
      d.text[i] = static_cast<char>(get(1));
  }
  std::size_t remaining() const noexcept { return m_in.size() - m_at; }
  bool ok() const noexcept { return m_ok; }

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

/// `M` as a field list sees it: mutable for the Reader, const for the Writer.
template <class Io, class M>
using Ref = std::conditional_t<Io::kReads, M&, const M&>;

/// A field whose valid values are [lo, hi]: an unsigned integer or an enum over one.
template <class T>
struct InRange {
  static_assert(std::is_unsigned_v<T> || std::is_enum_v<T>);
  T& value;
  std::remove_const_t<T> lo, hi;
};
template <class T>
InRange<T> in_range(T& value, std::type_identity_t<std::remove_const_t<T>> lo,
                    std::type_identity_t<std::remove_const_t<T>> hi) noexcept {
  return {value, lo, hi};
}

/// `count u8`, 1 to `Max`, then that many of `entries` (an array of at least `Max`).
template <std::size_t Max, class C, class A>
struct Counted {
  static_assert(Max <= std::tuple_size_v<std::remove_const_t<A>>);
  C& count;
  A& entries;
};
template <std::size_t Max, class C, class A>
Counted<Max, C, A> counted(C& count, A& entries) noexcept {
  return {count, entries};
}

/// One field, by its type: a Scalar, a bool (u8 0 or 1), a Detail (`detail_len u8` and text), or
/// a struct with a field list of its own.
template <class Io, class T>
void field(Io& io, T& v) noexcept {
  using U = std::remove_const_t<T>;
  if constexpr (std::is_same_v<U, bool>)
    io.flag(v);
  else if constexpr (Scalar<U>)
    io.scalar(v);
  else if constexpr (std::is_same_v<U, Detail>)
    io.text(v);
  else
    fields(io, v);  // declared below, found by argument-dependent lookup (Io is in wire::)
}
template <class Io, class T>
void field(Io& io, InRange<T> f) noexcept {
  io.bounded(f.value, f.lo, f.hi);
}
template <class Io, std::size_t Max, class C, class A>
void field(Io& io, Counted<Max, C, A> f) noexcept {
  if (!io.count(f.count, Max))  // guards the array: no more entries than it holds
    return;
  for (std::size_t i = 0; i < f.count; ++i)
    field(io, f.entries[i]);
}

/// Walks `f...` in order: the Writer writes them, the Reader reads them.
template <class Io, class... F>
void walk(Io& io, F&&... f) noexcept {
  (field(io, std::forward<F>(f)), ...);
}

// The layout of every message, each written once, in wire order (docs/protocol.md, section 3).
// The Writer walks a list to encode and the Reader walks the same list to decode, so the two
// cannot disagree.

template <class Io>
void fields(Io& io, Ref<Io, Snapshot> s) noexcept {
  walk(io, in_range(s.state, RigState::idle, RigState::fault),
       in_range(s.fault_code, 0, wire_code(RigFaultCode::hardware)), s.recoverable, s.held_z_m);
}

static_assert(std::is_same_v<decltype(RigLimits::max_periods), std::int32_t>,
              "RigLimits::max_periods travels as an i32");

template <class Io>
void fields(Io& io, Ref<Io, RigInfo> i) noexcept {
  auto& l = i.limits;  // const for the Writer
  walk(io, i.sample_rate_hz, i.plate_mass_kg, i.lever_radius_m, l.max_abs_z_m,
       l.max_abs_velocity_m_s, l.max_abs_acceleration_m_s2, l.min_period_s, l.max_period_s,
       l.max_periods);
}

template <class Io>
void fields(Io& io, Ref<Io, Sample> s) noexcept {
  walk(io, s.z_command_m, s.z_measured_m, s.x_rad, s.force_n);
}

/// Stop, EmergencyStop, ClearFault and Heartbeat: an empty payload.
template <class Io, class M>
requires std::is_empty_v<M>
void fields(Io&, M&) noexcept {}

template <class Io>
void fields(Io& io, Ref<Io, Hello> m) noexcept {
  walk(io, m.version, m.watchdog_ms, m.nonce);
}

template <class Io>
void fields(Io& io, Ref<Io, TrajectoryBegin> m) noexcept {
  walk(io, m.period_s, m.samples, m.crc32);
}

template <class Io>
void fields(Io& io, Ref<Io, TrajectoryChunk> m) noexcept {
  walk(io, m.offset, counted<kMaxChunkSamples>(m.count, m.setpoints_m));
}

template <class Io>
void fields(Io& io, Ref<Io, Start> m) noexcept {
  walk(io, m.settling_periods, m.periods);
}

template <class Io>
void fields(Io& io, Ref<Io, Resend> m) noexcept {
  walk(io, m.run_seq, m.first_index, m.count);
}

template <class Io>
void fields(Io& io, Ref<Io, HelloReply> m) noexcept {
  walk(io, m.version, m.nonce, m.info, in_range(m.max_trajectory_samples, 0, kMaxTrajectorySamples),
       m.snapshot);
}

template <class Io>
void fields(Io& io, Ref<Io, Ack> m) noexcept {
  walk(io, m.command_seq, m.snapshot);
}

template <class Io>
void fields(Io& io, Ref<Io, Nack> m) noexcept {
  walk(io, m.command_seq, in_range(m.code, NackCode::bad_message, NackCode::not_recoverable),
       m.snapshot, m.detail);
}

template <class Io>
void fields(Io& io, Ref<Io, Status> m) noexcept {
  walk(io, m.snapshot, m.run_seq, m.recorded_samples, m.start_time_s, m.detail);
}

template <class Io>
void fields(Io& io, Ref<Io, SampleBatch> m) noexcept {
  walk(io, m.run_seq, m.first_index, counted<kMaxBatchSamples>(m.count, m.samples));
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
    case Type::resend:
      message.emplace<Resend>();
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
  const auto type_byte = static_cast<std::uint8_t>(t);
  wire::walk(w, type_byte, seq);
  std::visit([&](const auto& m) { wire::fields(w, m); }, message);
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
  wire::walk(r, frame.seq);
  std::visit([&](auto& m) { wire::fields(r, m); }, frame.message);
  if (!r.ok() || r.remaining() != 0)
    return ParseError::bad_payload;
  return std::nullopt;
}

}  // namespace wpg::protocol
