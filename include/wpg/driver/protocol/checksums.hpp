/// @file
/// @brief The checksums of the rig protocol (docs/protocol.md, section 2): CRC-16/MCRF4XX over
/// every frame with MAVLink's per-type extra byte, and CRC-32 over an uploaded trajectory.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <span>

#include <wpg/driver/protocol/messages.hpp>

namespace wpg::protocol {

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

}  // namespace wpg::protocol
