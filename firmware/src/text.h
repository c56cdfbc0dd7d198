/* Small text building for Nack and Status details and the console, without a C library. */
#ifndef WPG_FW_TEXT_H
#define WPG_FW_TEXT_H

#include <stdint.h>

/* Text of at most TEXT_MAX characters; appends past the end are cut. */
#define TEXT_MAX 240u
typedef struct {
  char chars[TEXT_MAX + 1];
  uint32_t len;
} text;

void text_clear(text* t);
void text_add(text* t, const char* s);
void text_add_u32(text* t, uint32_t v);
void text_add_i32(text* t, int32_t v);
/* Six significant digits, as printf's %g does. */
void text_add_f64(text* t, double v);

#endif
