#include "text.h"

#include <string.h>

void text_clear(text* t) {
  t->len = 0;
  t->chars[0] = '\0';
}

static void add_char(text* t, char c) {
  if (t->len < TEXT_MAX) {
    t->chars[t->len++] = c;
    t->chars[t->len] = '\0';
  }
}

void text_add(text* t, const char* s) {
  while (*s != '\0')
    add_char(t, *s++);
}

void text_add_u32(text* t, uint32_t v) {
  char digits[10];
  int n = 0;
  do {
    digits[n++] = (char)('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  while (n > 0)
    add_char(t, digits[--n]);
}

void text_add_i32(text* t, int32_t v) {
  if (v < 0) {
    add_char(t, '-');
    text_add_u32(t, 0u - (uint32_t)v);
  } else {
    text_add_u32(t, (uint32_t)v);
  }
}

void text_add_f64(text* t, double v) {
  uint64_t bits;
  memcpy(&bits, &v, sizeof bits);
  if (((bits >> 52) & 0x7FFu) == 0x7FFu) {
    text_add(t, (bits & 0xFFFFFFFFFFFFFull) != 0 ? "nan" : (v < 0.0 ? "-inf" : "inf"));
    return;
  }
  if (v < 0.0) {
    add_char(t, '-');
    v = -v;
  }
  if (v == 0.0) {
    add_char(t, '0');
    return;
  }
  int e = 0;
  while (v >= 10.0) {
    v /= 10.0;
    ++e;
  }
  while (v < 1.0) {
    v *= 10.0;
    --e;
  }
  uint32_t m = (uint32_t)(v * 100000.0 + 0.5); /* 6 digits */
  if (m >= 1000000u) {
    m /= 10u;
    ++e;
  }
  char d[6];
  for (int i = 5; i >= 0; --i, m /= 10u)
    d[i] = (char)('0' + m % 10u);
  int last = 5; /* the last digit to print: trailing zeros are dropped */
  while (last > 0 && d[last] == '0')
    --last;
  if (e < -4 || e >= 6) {
    add_char(t, d[0]);
    if (last > 0) {
      add_char(t, '.');
      for (int i = 1; i <= last; ++i)
        add_char(t, d[i]);
    }
    add_char(t, 'e');
    add_char(t, e < 0 ? '-' : '+');
    const uint32_t ae = (uint32_t)(e < 0 ? -e : e);
    if (ae < 10u)
      add_char(t, '0');
    text_add_u32(t, ae);
  } else if (e < 0) {
    text_add(t, "0.");
    for (int i = -1; i > e; --i)
      add_char(t, '0');
    for (int i = 0; i <= last; ++i)
      add_char(t, d[i]);
  } else {
    for (int i = 0; i <= e; ++i)
      add_char(t, d[i]);
    if (last > e) {
      add_char(t, '.');
      for (int i = e + 1; i <= last; ++i)
        add_char(t, d[i]);
    }
  }
}
