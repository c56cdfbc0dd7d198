/* The byte level of the rig protocol (docs/protocol.md, section 2): COBS, CRC-16/MCRF4XX with
 * its crc_extra byte, CRC-32/IEEE, and little-endian fields. Written from the document alone. */
#ifndef WPG_FW_WIRE_H
#define WPG_FW_WIRE_H

#include <stdint.h>

/* Size limits of section 2. */
#define WIRE_MAX_PAYLOAD 1000u
#define WIRE_MAX_FRAME 1007u   /* 5 header + payload + 2 CRC */
#define WIRE_MAX_ENCODED 1012u /* COBS of WIRE_MAX_FRAME plus the 0x00 delimiter */
#define WIRE_MIN_FRAME 7u
#define WIRE_MAX_CHUNK_SAMPLES 64u
#define WIRE_MAX_BATCH_SAMPLES 30u
#define WIRE_MAX_DETAIL 240u

/* CRC-16/MCRF4XX (poly 0x1021 reflected = 0x8408, init 0xFFFF, no final xor), continued from
 * `crc` over `n` bytes. */
uint16_t wire_crc16(uint16_t crc, const uint8_t* bytes, uint32_t n);
/* (37 * type + 11) mod 256, the byte appended to every frame's CRC. */
uint8_t wire_crc_extra(uint8_t type);
/* CRC-32/IEEE (poly 0x04C11DB7 reflected = 0xEDB88320, init and final xor 0xFFFFFFFF), continued
 * from a running register `state` (start at 0xFFFFFFFF, xor the result with 0xFFFFFFFF). */
uint32_t wire_crc32_update(uint32_t state, const uint8_t* bytes, uint32_t n);

/* COBS-encodes `n` bytes into `out` (room for n + n / 254 + 2) and appends the 0x00 delimiter.
 * Returns the bytes written. */
uint32_t wire_cobs_encode(const uint8_t* in, uint32_t n, uint8_t* out);
/* Decodes one COBS block (without its delimiter) into `out` of `room` bytes. Returns the decoded
 * length, or -1 if the block is malformed or does not fit. */
int32_t wire_cobs_decode(const uint8_t* in, uint32_t n, uint8_t* out, uint32_t room);

/* Little-endian fields. */
void wire_put_u16(uint8_t* at, uint16_t v);
void wire_put_u32(uint8_t* at, uint32_t v);
void wire_put_f64(uint8_t* at, double v);
uint16_t wire_get_u16(const uint8_t* at);
uint32_t wire_get_u32(const uint8_t* at);
double wire_get_f64(const uint8_t* at);

#endif
