#include "wire.h"

#include <string.h>

uint16_t wire_crc16(uint16_t crc, const uint8_t* bytes, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    crc ^= bytes[i];
    for (int k = 0; k < 8; ++k)
      crc = (crc & 1u) ? (uint16_t)((crc >> 1) ^ 0x8408u) : (uint16_t)(crc >> 1);
  }
  return crc;
}

uint8_t wire_crc_extra(uint8_t type) {
  return (uint8_t)(37u * type + 11u);
}

uint32_t wire_crc32_update(uint32_t state, const uint8_t* bytes, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    state ^= bytes[i];
    for (int k = 0; k < 8; ++k)
      state = (state & 1u) ? (state >> 1) ^ 0xEDB88320u : state >> 1;
  }
  return state;
}

uint32_t wire_cobs_encode(const uint8_t* in, uint32_t n, uint8_t* out) {
  uint32_t code_at = 0, w = 1;
  uint8_t code = 1;
  for (uint32_t i = 0; i < n; ++i) {
    if (in[i] != 0) {
      out[w++] = in[i];
      ++code;
    }
    if (in[i] == 0 || code == 0xFF) {
      out[code_at] = code;
      code_at = w++;
      code = 1;
    }
  }
  out[code_at] = code;
  out[w++] = 0x00;
  return w;
}

int32_t wire_cobs_decode(const uint8_t* in, uint32_t n, uint8_t* out, uint32_t room) {
  uint32_t r = 0, w = 0;
  while (r < n) {
    const uint8_t code = in[r++];
    if (code == 0 || r + code - 1u > n)
      return -1;
    for (uint8_t k = 1; k < code; ++k) {
      if (in[r] == 0 || w == room)
        return -1;
      out[w++] = in[r++];
    }
    if (code != 0xFF && r < n) {
      if (w == room)
        return -1;
      out[w++] = 0;
    }
  }
  return (int32_t)w;
}

void wire_put_u16(uint8_t* at, uint16_t v) {
  at[0] = (uint8_t)v;
  at[1] = (uint8_t)(v >> 8);
}

void wire_put_u32(uint8_t* at, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    at[i] = (uint8_t)(v >> (8 * i));
}

void wire_put_f64(uint8_t* at, double v) {
  uint64_t bits;
  memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 8; ++i)
    at[i] = (uint8_t)(bits >> (8 * i));
}

uint16_t wire_get_u16(const uint8_t* at) {
  return (uint16_t)(at[0] | (at[1] << 8));
}

uint32_t wire_get_u32(const uint8_t* at) {
  return (uint32_t)at[0] | ((uint32_t)at[1] << 8) | ((uint32_t)at[2] << 16) |
         ((uint32_t)at[3] << 24);
}

double wire_get_f64(const uint8_t* at) {
  uint64_t bits = 0;
  for (int i = 0; i < 8; ++i)
    bits |= (uint64_t)at[i] << (8 * i);
  double v;
  memcpy(&v, &bits, sizeof v);
  return v;
}
