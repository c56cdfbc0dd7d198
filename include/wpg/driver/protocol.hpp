/// @file
/// @brief The wire protocol between PlateDriver and a plate controller (docs/protocol.md).
///
/// A frame is `type u8 | seq u32 | payload | crc u16`, all little-endian, COBS-encoded and
/// terminated by 0x00, so that a receiver resynchronises at the next delimiter after garbage. The
/// CRC is CRC-16/MCRF4XX over type, seq and payload, followed (as in MAVLink) by a per-type extra
/// byte that binds the CRC to the type byte. A payload whose layout the two sides disagree on is
/// caught by parse_frame()'s exact length check and by the version in Hello (kVersion), not by the
/// CRC. Every size is bounded by a constant, every buffer is fixed, and nothing allocates.
///
/// By job: protocol/messages.hpp (limits, types, message structs), protocol/checksums.hpp (CRCs),
/// protocol/cobs.hpp (byte stuffing, FrameDecoder), protocol/codec.hpp (layout, frames).
#pragma once

#include <wpg/driver/protocol/checksums.hpp>
#include <wpg/driver/protocol/cobs.hpp>
#include <wpg/driver/protocol/codec.hpp>
#include <wpg/driver/protocol/messages.hpp>
