// libFuzzer target for the rig protocol's receive path: the COBS stream decoder, the frame
// parser and every message parser. Properties checked on every input, besides the sanitizers':
// - a frame that parses re-encodes to exactly the bytes it came from (the layout is canonical);
// - COBS decoding inverts COBS encoding;
// - nothing reads or writes out of bounds, whatever the lengths and counts claim.
// The second half re-frames the input with a valid CRC, so that the payload parsers see inputs
// the CRC would otherwise reject.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include <wpg/driver/protocol.hpp>

namespace {

namespace p = wpg::protocol;

/// Parses `raw`; if it parses, checks that it re-encodes to the same bytes.
void parse_and_reencode(std::span<const std::uint8_t> raw) {
  p::Frame frame;
  if (p::parse_frame(raw, frame))
    return;
  std::array<std::uint8_t, p::kMaxFrame> again{};
  const std::size_t n = p::write_frame(frame.message, frame.seq, again);
  if (n != raw.size() || std::memcmp(again.data(), raw.data(), n) != 0)
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);

  // 1. The input as a byte stream off the wire.
  p::FrameDecoder decoder;
  for (std::uint8_t b : input) {
    const auto raw = decoder.push(b);
    if (!raw.empty())
      parse_and_reencode(raw);
  }

  // 2. The input as one decoded frame.
  parse_and_reencode(input);

  // 3. The input as the body of a frame with a correct CRC for its type byte.
  if (size >= 1 && size <= p::kMaxFrame - p::kCrcSize) {
    std::vector<std::uint8_t> framed(input.begin(), input.end());
    std::uint16_t crc = p::crc16_mcrf4xx(framed);
    crc = p::crc16_accumulate(p::crc_extra(static_cast<p::Type>(framed[0])), crc);
    framed.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    framed.push_back(static_cast<std::uint8_t>(crc >> 8));
    parse_and_reencode(framed);
  }

  // 4. COBS round trip of the input.
  if (size <= p::kMaxFrame) {
    std::array<std::uint8_t, p::kMaxEncoded> encoded{};
    const std::size_t n = p::cobs_encode(input, encoded);
    std::array<std::uint8_t, p::kMaxFrame> decoded{};
    const auto back = p::cobs_decode(std::span<const std::uint8_t>(encoded).first(n - 1), decoded);
    if (!back || *back != size || (size > 0 && std::memcmp(decoded.data(), data, size) != 0))
      std::abort();
  }
  return 0;
}
