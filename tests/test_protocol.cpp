// The rig protocol: checksums against the standards' check values, COBS against the examples of
// Cheshire & Baker (1999), frames and messages round trip, garbage resynchronises, limits reject.
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include <wpg/core/random.hpp>
#include <wpg/driver/protocol.hpp>

namespace {

namespace p = wpg::protocol;
using Bytes = std::vector<std::uint8_t>;

std::span<const std::uint8_t> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Crc, MatchesTheCatalogueCheckValues) {
  // The "check" entries of the CRC catalogue (reveng): the CRC of the ASCII digits 1..9.
  EXPECT_EQ(p::crc16_mcrf4xx(bytes_of("123456789")), 0x6F91);
  EXPECT_EQ(p::crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(p::crc16_mcrf4xx({}), 0xFFFF);  // init, no final xor
  EXPECT_EQ(p::crc32({}), 0u);
}

TEST(Crc, ContinuesAcrossPieces) {
  EXPECT_EQ(p::crc32(bytes_of("6789"), p::crc32(bytes_of("12345"))), 0xCBF43926u);
  EXPECT_EQ(p::crc16_mcrf4xx(bytes_of("6789"), p::crc16_mcrf4xx(bytes_of("12345"))), 0x6F91);
}

TEST(Crc, OfDoublesUsesLittleEndianBytes) {
  // 1.0 is 0x3FF0000000000000: bytes 00 00 00 00 00 00 F0 3F on the wire.
  const std::array<std::uint8_t, 8> le{0, 0, 0, 0, 0, 0, 0xF0, 0x3F};
  const double one[] = {1.0};
  EXPECT_EQ(p::crc32_of(one), p::crc32(le));
}

Bytes cobs(const Bytes& in) {
  Bytes out(in.size() + in.size() / 254 + 2);
  out.resize(p::cobs_encode(in, out));
  return out;
}

TEST(Cobs, MatchesThePaperExamples) {
  EXPECT_EQ(cobs({0x00}), (Bytes{0x01, 0x01, 0x00}));
  EXPECT_EQ(cobs({0x00, 0x00}), (Bytes{0x01, 0x01, 0x01, 0x00}));
  EXPECT_EQ(cobs({0x11, 0x22, 0x00, 0x33}), (Bytes{0x03, 0x11, 0x22, 0x02, 0x33, 0x00}));
  EXPECT_EQ(cobs({0x11, 0x00, 0x00, 0x00}), (Bytes{0x02, 0x11, 0x01, 0x01, 0x01, 0x00}));
  Bytes run(254);
  for (std::size_t i = 0; i < run.size(); ++i)
    run[i] = static_cast<std::uint8_t>(i + 1);
  const Bytes enc = cobs(run);
  ASSERT_EQ(enc.size(), 257u);  // 0xFF, 254 bytes, 0x01, delimiter
  EXPECT_EQ(enc.front(), 0xFF);
  EXPECT_EQ(enc[255], 0x01);
}

TEST(Cobs, RoundTripsRandomBlocksAndNeverEmitsZeroInside) {
  wpg::Rng rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const auto n = static_cast<std::size_t>(wpg::detail::uniform01(rng) * 800);
    Bytes in(n);
    for (auto& b : in)  // many zeros and many long non-zero runs
      b = wpg::detail::uniform01(rng) < 0.3 ? 0 : static_cast<std::uint8_t>(rng() % 255 + 1);
    const Bytes enc = cobs(in);
    ASSERT_EQ(enc.back(), 0x00);
    for (std::size_t i = 0; i + 1 < enc.size(); ++i)
      ASSERT_NE(enc[i], 0x00);
    Bytes dec(n + 1);
    const auto size = p::cobs_decode(std::span(enc).first(enc.size() - 1), dec);
    ASSERT_TRUE(size.has_value());
    dec.resize(*size);
    EXPECT_EQ(dec, in);
  }
}

TEST(Cobs, RejectsMalformedBlocks) {
  std::array<std::uint8_t, 16> out{};
  const Bytes overrun{0x05, 0x11, 0x22};  // promises four data bytes, has two
  EXPECT_FALSE(p::cobs_decode(overrun, out).has_value());
  const Bytes zero{0x03, 0x00, 0x22};
  EXPECT_FALSE(p::cobs_decode(zero, out).has_value());
  const Bytes big{0x03, 0x11, 0x22};
  std::array<std::uint8_t, 1> tiny{};
  EXPECT_FALSE(p::cobs_decode(big, tiny).has_value());
}

/// Every message type with non-default fields.
std::vector<p::Message> examples() {
  p::TrajectoryChunk chunk;
  chunk.offset = 128;
  chunk.count = p::kMaxChunkSamples;
  for (std::size_t i = 0; i < chunk.count; ++i)
    chunk.setpoints_m[i] = 0.001 * static_cast<double>(i) - 0.03;
  p::SampleBatch batch;
  batch.run_seq = 77;
  batch.first_index = 990;
  batch.count = 10;
  for (std::size_t i = 0; i < batch.count; ++i)
    batch.samples[i] = {0.01 * static_cast<double>(i), -1e-300, 1e300, -0.0};
  p::Nack nack{.command_seq = 9,
               .code = p::NackCode::limit_violation,
               .snapshot = {p::RigState::fault, 3, true, 0.0125}};
  nack.detail.assign("RigInterface::run: |setpoints[3]| must be <= 0.05 m");
  p::Status status{.snapshot = {p::RigState::running, 0, false, -0.02},
                   .run_seq = 5,
                   .recorded_samples = 1000,
                   .start_time_s = 12.5};
  status.detail.assign("x");
  p::HelloReply hello_reply;
  hello_reply.nonce = 0xDEADBEEF;
  hello_reply.info.sample_rate_hz = 500.0;
  hello_reply.info.limits.max_periods = 77;
  return {p::Hello{.version = 1, .watchdog_ms = 150, .nonce = 42},
          p::TrajectoryBegin{.period_s = 1.0 / 3.0, .samples = 333, .crc32 = 0x12345678},
          chunk,
          p::Start{.settling_periods = 2, .periods = -1},
          p::Stop{},
          p::EmergencyStop{},
          p::ClearFault{},
          p::Heartbeat{},
          p::Resend{.run_seq = 41, .first_index = 90, .count = 30},
          hello_reply,
          p::Ack{.command_seq = 0xFFFFFFFF, .snapshot = {p::RigState::idle, 0, false, 0.03}},
          nack,
          status,
          batch};
}

TEST(Frame, EveryMessageRoundTripsBitForBit) {
  std::uint32_t seq = 1;
  for (const p::Message& m : examples()) {
    std::array<std::uint8_t, p::kMaxEncoded> wire{};
    const std::size_t n = p::encode(m, seq, wire);
    ASSERT_GT(n, 0u);
    p::FrameDecoder decoder;
    std::span<const std::uint8_t> raw;
    for (std::size_t i = 0; i < n; ++i) {
      raw = decoder.push(wire[i]);
      if (i + 1 < n) {
        ASSERT_TRUE(raw.empty());
      }
    }
    p::Frame f;
    ASSERT_EQ(p::parse_frame(raw, f), std::nullopt) << "type " << int(p::type_of(m));
    EXPECT_EQ(f.seq, seq);
    EXPECT_EQ(f.message.index(), m.index());
    EXPECT_TRUE(f.message == m) << "type " << int(p::type_of(m));
    seq = seq * 2654435761u;
  }
}

TEST(Frame, LayoutIsLittleEndianTypeSeqPayloadCrc) {
  std::array<std::uint8_t, p::kMaxFrame> raw{};
  const std::size_t n = p::write_frame(p::Ack{.command_seq = 0x01020304}, 0xA1B2C3D4, raw);
  ASSERT_EQ(n, 5u + 4u + 11u + 2u);
  EXPECT_EQ(raw[0], 0x82);
  EXPECT_EQ((Bytes(raw.begin() + 1, raw.begin() + 9)),
            (Bytes{0xD4, 0xC3, 0xB2, 0xA1, 0x04, 0x03, 0x02, 0x01}));
  // The CRC is MCRF4XX over the frame body, then the type's extra byte.
  std::uint16_t crc = p::crc16_mcrf4xx(std::span(raw).first(n - 2));
  crc = p::crc16_accumulate(p::crc_extra(p::Type::ack), crc);
  EXPECT_EQ(raw[n - 2], crc & 0xFF);
  EXPECT_EQ(raw[n - 1], crc >> 8);
}

/// The payload of `message` as write_frame() lays it out: the frame without header and CRC.
Bytes payload_of(const p::Message& message) {
  std::array<std::uint8_t, p::kMaxFrame> raw{};
  const std::size_t n = p::write_frame(message, 1, raw);
  if (n < p::kHeaderSize + p::kCrcSize)
    return {};
  return Bytes(raw.begin() + p::kHeaderSize, raw.begin() + static_cast<std::ptrdiff_t>(n - 2));
}

TEST(Frame, PayloadSizesAreThoseOfTheSpecification) {
  // docs/protocol.md, section 3. Encoder and decoder share one field list per message, so a
  // round trip cannot see a layout change: these sizes and the bytes below pin it.
  const std::size_t sizes[] = {
      8, 16, 5 + 8 * p::kMaxChunkSamples, 8, 0, 0, 0, 0, 12, 89, 15, 17 + 51, 28 + 1, 9 + 32 * 10};
  const std::vector<p::Message> all = examples();
  ASSERT_EQ(all.size(), std::size(sizes));
  for (std::size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(payload_of(all[i]).size(), sizes[i]) << "type " << int(p::type_of(all[i]));
}

/// `v` as little-endian bytes, `bytes` of them.
void append_le(Bytes& out, std::uint64_t v, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i, v >>= 8)
    out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}

TEST(Frame, PayloadsFollowTheSpecificationFieldByField) {
  p::Nack nack{.command_seq = 0x0A0B0C0D,
               .code = p::NackCode::limit_violation,
               .snapshot = {p::RigState::fault, 4, true, 0.0125}};
  nack.detail.assign("ab");
  Bytes want;  // command_seq u32, code u8, Snapshot (state, fault, recoverable, held_z_m), detail
  append_le(want, 0x0A0B0C0D, 4);
  want.insert(want.end(), {6, 2, 4, 1});
  append_le(want, std::bit_cast<std::uint64_t>(0.0125), 8);
  want.insert(want.end(), {2, 'a', 'b'});
  EXPECT_EQ(payload_of(nack), want);

  p::HelloReply reply;
  reply.nonce = 0xDEADBEEF;
  reply.max_trajectory_samples = 4096;
  reply.snapshot = {p::RigState::running, 0, false, -0.5};
  const wpg::RigInfo& info = reply.info;
  want.clear();  // version, nonce, RigInfo as f64s and max_periods i32, max samples, Snapshot
  append_le(want, p::kVersion, 2);
  append_le(want, 0xDEADBEEF, 4);
  for (const double v :
       {info.sample_rate_hz, info.plate_mass_kg, info.lever_radius_m, info.limits.max_abs_z_m,
        info.limits.max_abs_velocity_m_s, info.limits.max_abs_acceleration_m_s2,
        info.limits.min_period_s, info.limits.max_period_s})
    append_le(want, std::bit_cast<std::uint64_t>(v), 8);
  append_le(want, static_cast<std::uint32_t>(info.limits.max_periods), 4);
  append_le(want, 4096, 4);
  want.insert(want.end(), {1, 0, 0});
  append_le(want, std::bit_cast<std::uint64_t>(-0.5), 8);
  EXPECT_EQ(payload_of(reply), want);

  p::SampleBatch batch;
  batch.run_seq = 3;
  batch.first_index = 60;
  batch.count = 1;
  batch.samples[0] = {0.25, -0.25, 1.5, -3.0};
  want.clear();  // run_seq, first_index, count, then z_command_m, z_measured_m, x_rad, force_n
  append_le(want, 3, 4);
  append_le(want, 60, 4);
  want.push_back(1);
  for (const double v : {0.25, -0.25, 1.5, -3.0})
    append_le(want, std::bit_cast<std::uint64_t>(v), 8);
  EXPECT_EQ(payload_of(batch), want);

  want.clear();  // Resend: run_seq, first_index, count, u32 each
  append_le(want, 0x01020304, 4);
  append_le(want, 60, 4);
  append_le(want, 90, 4);
  EXPECT_EQ(payload_of(p::Resend{.run_seq = 0x01020304, .first_index = 60, .count = 90}), want);
  EXPECT_EQ(int(p::type_of(p::Resend{})), 0x09);
  EXPECT_FALSE(p::is_command(p::Type::resend));  // never acknowledged: the batches answer it
}

TEST(Frame, EverySingleBitFlipIsDetected) {
  std::array<std::uint8_t, p::kMaxFrame> raw{};
  const std::size_t n = p::write_frame(examples()[1], 3, raw);
  for (std::size_t bit = 0; bit < 8 * n; ++bit) {
    auto copy = raw;
    copy[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    p::Frame f;
    EXPECT_NE(p::parse_frame(std::span(copy).first(n), f), std::nullopt) << bit;
  }
}

TEST(Frame, ParseRejectsWithAReason) {
  p::Frame f;
  EXPECT_EQ(p::parse_frame(Bytes{0x82, 0, 0}, f), p::ParseError::too_short);
  EXPECT_EQ(p::parse_frame(Bytes(p::kMaxFrame + 1, 0x55), f), p::ParseError::too_long);
  // A valid CRC over an unknown type.
  Bytes unknown{0x42, 1, 0, 0, 0};
  std::uint16_t crc = p::crc16_mcrf4xx(unknown);
  crc = p::crc16_accumulate(p::crc_extra(static_cast<p::Type>(0x42)), crc);
  unknown.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  unknown.push_back(static_cast<std::uint8_t>(crc >> 8));
  EXPECT_EQ(p::parse_frame(unknown, f), p::ParseError::unknown_type);
}

/// A frame with a correct CRC around an arbitrary body, to test the payload checks themselves.
Bytes framed(p::Type type, const Bytes& payload) {
  Bytes raw{static_cast<std::uint8_t>(type), 1, 0, 0, 0};
  for (std::uint8_t b : payload)
    raw.push_back(b);
  std::uint16_t crc = p::crc16_mcrf4xx(raw);
  crc = p::crc16_accumulate(p::crc_extra(type), crc);
  raw.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  raw.push_back(static_cast<std::uint8_t>(crc >> 8));
  return raw;
}

TEST(Frame, CountsBeyondTheLimitsAreRejected) {
  p::Frame f;
  // A chunk claiming 65 setpoints (the limit is 64), with the bytes to match.
  Bytes chunk{0, 0, 0, 0, 65};
  chunk.resize(chunk.size() + 65 * 8, 0);
  EXPECT_EQ(p::parse_frame(framed(p::Type::trajectory_chunk, chunk), f),
            p::ParseError::bad_payload);
  Bytes small{0, 0, 0, 0, 65};
  small.resize(small.size() + 64 * 8, 0);
  EXPECT_EQ(p::parse_frame(framed(p::Type::trajectory_chunk, small), f),
            p::ParseError::bad_payload);
  // A count that disagrees with the bytes present, and a zero count.
  Bytes batch{0, 0, 0, 0, 0, 0, 0, 0, 2};
  batch.resize(batch.size() + 32, 0);
  EXPECT_EQ(p::parse_frame(framed(p::Type::sample_batch, batch), f), p::ParseError::bad_payload);
  EXPECT_EQ(p::parse_frame(framed(p::Type::sample_batch, Bytes(9, 0)), f),
            p::ParseError::bad_payload);
  // A detail longer than kMaxDetail, an unknown nack code, a trailing byte.
  Bytes nack{1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 255};
  nack.resize(nack.size() + 255, 'a');
  EXPECT_EQ(p::parse_frame(framed(p::Type::nack, nack), f), p::ParseError::bad_payload);
  Bytes code{1, 0, 0, 0, 99, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(p::parse_frame(framed(p::Type::nack, code), f), p::ParseError::bad_payload);
  EXPECT_EQ(p::parse_frame(framed(p::Type::heartbeat, {7}), f), p::ParseError::bad_payload);
  EXPECT_EQ(p::parse_frame(framed(p::Type::heartbeat, {}), f), std::nullopt);
  // A hello reply advertising more setpoints than kMaxTrajectorySamples.
  std::array<std::uint8_t, p::kMaxFrame> raw{};
  p::HelloReply reply;
  reply.max_trajectory_samples = p::kMaxTrajectorySamples + 1;
  const std::size_t n = p::write_frame(reply, 1, raw);
  EXPECT_EQ(p::parse_frame(std::span(raw).first(n), f), p::ParseError::bad_payload);
}

TEST(FrameDecoder, ResynchronisesAfterGarbageAndDiscardsOversizedBlocks) {
  std::array<std::uint8_t, p::kMaxEncoded> wire{};
  const std::size_t n = p::encode(p::Start{.settling_periods = 1, .periods = 3}, 12, wire);
  p::FrameDecoder decoder;
  std::vector<std::uint8_t> stream;
  wpg::Rng rng(3);
  for (int i = 0; i < 100; ++i)  // noise, then a torn half frame
    stream.push_back(static_cast<std::uint8_t>(rng()));
  stream.insert(stream.end(), wire.begin() + 3, wire.begin() + static_cast<std::ptrdiff_t>(n));
  stream.insert(stream.end(), wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(n));
  stream.insert(stream.end(), 5000, 0x7F);  // an endless block: overflows the buffer
  stream.push_back(0x00);
  stream.insert(stream.end(), wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(n));
  int good = 0;
  for (std::uint8_t b : stream) {
    const auto raw = decoder.push(b);
    p::Frame f;
    if (!raw.empty() && !p::parse_frame(raw, f)) {
      ++good;
      EXPECT_EQ(f.seq, 12u);
      EXPECT_TRUE((f.message == p::Message{p::Start{.settling_periods = 1, .periods = 3}}));
    }
  }
  EXPECT_EQ(good, 2);
  EXPECT_GE(decoder.discarded(), 1u);
}

TEST(Frame, MaximalMessagesFitTheBounds) {
  // The largest message of each kind encodes within kMaxEncoded.
  for (const p::Message& m : examples()) {
    std::array<std::uint8_t, p::kMaxFrame> raw{};
    EXPECT_LE(p::write_frame(m, 1, raw), p::kMaxFrame);
  }
  p::SampleBatch full;
  full.count = p::kMaxBatchSamples;
  std::array<std::uint8_t, p::kMaxFrame> raw{};
  EXPECT_LE(p::write_frame(full, 1, raw), p::kMaxFrame);
  EXPECT_LE(p::kHeaderSize + 9 + 32 * p::kMaxBatchSamples + p::kCrcSize, p::kMaxFrame);
}

TEST(Frame, AMessageWithACountBeyondItsLimitIsNotEncoded) {
  // The encoder refuses what the decoder would reject, instead of sending a frame whose count
  // disagrees with its payload.
  std::array<std::uint8_t, p::kMaxFrame> raw{};
  std::array<std::uint8_t, p::kMaxEncoded> wire{};
  for (const int count : {0, 65, 255}) {
    p::TrajectoryChunk chunk;
    chunk.count = static_cast<std::uint8_t>(count);
    EXPECT_EQ(p::write_frame(chunk, 1, raw), 0u) << count;
    EXPECT_EQ(p::encode(chunk, 1, wire), 0u) << count;
  }
  for (const int count : {0, 31, 255}) {
    p::SampleBatch batch;
    batch.count = static_cast<std::uint8_t>(count);
    EXPECT_EQ(p::write_frame(batch, 1, raw), 0u) << count;
    EXPECT_EQ(p::encode(batch, 1, wire), 0u) << count;
  }
  // At the limits they encode, to exactly the size the layout gives, and parse back.
  p::TrajectoryChunk chunk;
  chunk.count = p::kMaxChunkSamples;
  chunk.setpoints_m.back() = 0.25;
  const std::size_t n = p::write_frame(chunk, 1, raw);
  EXPECT_EQ(n, p::kHeaderSize + 5 + 8 * p::kMaxChunkSamples + p::kCrcSize);
  p::Frame f;
  ASSERT_EQ(p::parse_frame(std::span(raw).first(n), f), std::nullopt);
  EXPECT_TRUE(f.message == p::Message{chunk});
  p::SampleBatch batch;
  batch.count = p::kMaxBatchSamples;
  EXPECT_EQ(p::write_frame(batch, 1, raw),
            p::kHeaderSize + 9 + 32 * p::kMaxBatchSamples + p::kCrcSize);
}

TEST(Frame, EqualityComparesNoMoreThanTheArraysHold) {
  // Counts beyond the limits compare the arrays' entries only (ASan sees any read past them).
  p::TrajectoryChunk a;
  a.count = 200;
  a.setpoints_m.fill(0.5);
  p::TrajectoryChunk b = a;
  EXPECT_TRUE(a == b);
  b.setpoints_m.back() = -0.5;
  EXPECT_FALSE(a == b);
  p::SampleBatch x;
  x.count = 255;
  x.samples.fill({1.0, 2.0, 3.0, 4.0});
  p::SampleBatch y = x;
  EXPECT_TRUE(x == y);
  y.samples.back().force_n = 5.0;
  EXPECT_FALSE(x == y);
  // A detail whose size was set beyond kMaxDetail reads as its first kMaxDetail bytes, as sent.
  p::Detail d;
  d.text.fill('a');
  d.size = 250;
  EXPECT_EQ(d.view(), std::string(p::kMaxDetail, 'a'));
  p::Detail cut;
  cut.assign(std::string(250, 'a'));
  EXPECT_EQ(cut.size, p::kMaxDetail);
  EXPECT_TRUE(d == cut);
}

TEST(Snapshot, FaultCodesMapBackToRigFaults) {
  const auto f = p::fault_of(
      {p::RigState::fault, p::wire_code(wpg::RigFaultCode::overload), true, 0.0}, "trip");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->code, wpg::RigFaultCode::overload);
  EXPECT_TRUE(f->recoverable);
  EXPECT_EQ(f->detail, "trip");
  EXPECT_FALSE(p::fault_of({}, "").has_value());
}

}  // namespace
