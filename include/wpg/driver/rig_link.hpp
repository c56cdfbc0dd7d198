/// @file
/// @brief RigLink: whole protocol frames over a Transport, for both ends of the rig protocol
/// (PlateDriver on the host, RigEmulator::serve() on the rig).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

#include <wpg/driver/protocol.hpp>
#include <wpg/driver/transport.hpp>

namespace wpg {

/// Counters of a link, for logs and tests.
struct LinkStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;  ///< valid frames
  std::uint64_t bad_frames = 0;       ///< failed COBS, CRC or layout
};

/// Sends and receives whole frames over a Transport it owns. No allocation after construction.
class RigLink {
 public:
  explicit RigLink(Transport transport) : m_transport(std::move(transport)) {}

  Transport& transport() noexcept { return m_transport; }
  /// True if receive() has bytes to look at without waiting: buffered, or ready on the transport.
  bool readable() const noexcept { return m_rx_at < m_rx_end || m_transport.readable(); }
  /// The counters; bad_frames includes blocks the decoder discarded.
  LinkStats stats() const noexcept {
    LinkStats s = m_stats;
    s.bad_frames += m_decoder.discarded();
    return s;
  }

  /// Encodes `message` with sequence number `seq`; the bytes stay valid until the next call.
  std::span<std::uint8_t> encode(const protocol::Message& message, std::uint32_t seq) noexcept {
    return std::span<std::uint8_t>(m_tx).first(protocol::encode(message, seq, m_tx));
  }

  /// Writes already encoded bytes by `deadline`.
  IoStatus write(std::span<const std::uint8_t> bytes, SteadyClock::time_point deadline) noexcept {
    ++m_stats.frames_sent;
    return m_transport.write_all(bytes, deadline);
  }

  /// Encodes and writes `message`.
  IoStatus send(const protocol::Message& message, std::uint32_t seq,
                SteadyClock::time_point deadline) noexcept {
    return write(encode(message, seq), deadline);
  }

  /// Waits until `deadline` for the next valid frame, skipping garbage. Bytes already there are
  /// read even once the deadline has passed (a deadline of now polls), but the deadline is checked
  /// after every read and every discarded frame: a peer that streams garbage, torn frames or a
  /// trickle of bytes cannot hold the call past it.
  IoStatus receive(protocol::Frame& frame, SteadyClock::time_point deadline) noexcept {
    for (bool has_read = false;; has_read = true) {
      while (m_rx_at < m_rx_end) {
        const auto raw = m_decoder.push(m_rx[m_rx_at++]);
        if (raw.empty())
          continue;
        if (!protocol::parse_frame(raw, frame)) {
          ++m_stats.frames_received;
          return IoStatus::ok;
        }
        ++m_stats.bad_frames;
        if (SteadyClock::now() >= deadline)
          return IoStatus::timeout;
      }
      if (has_read && SteadyClock::now() >= deadline)
        return IoStatus::timeout;
      std::size_t got = 0;
      const IoStatus s = m_transport.read_some(m_rx, got, deadline);
      if (s != IoStatus::ok)
        return s;
      m_rx_at = 0;
      m_rx_end = got;
    }
  }

 private:
  Transport m_transport;
  protocol::FrameDecoder m_decoder;
  std::array<std::uint8_t, 4096> m_rx{};
  std::size_t m_rx_at = 0, m_rx_end = 0;
  std::array<std::uint8_t, protocol::kMaxEncoded> m_tx{};
  LinkStats m_stats;
};

}  // namespace wpg
