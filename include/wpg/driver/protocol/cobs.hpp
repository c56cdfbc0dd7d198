/// @file
/// @brief Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999) for the rig protocol
/// (docs/protocol.md, section 2), and FrameDecoder, which cuts a byte stream into frames at the
/// 0x00 delimiters. Fixed buffers only: garbage on the line costs nothing else.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include <wpg/driver/protocol/messages.hpp>

namespace wpg::protocol {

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

}  // namespace wpg::protocol
