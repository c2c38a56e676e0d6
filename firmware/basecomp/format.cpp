#include "size_opt.h"  // first: the size options (size_opt.h)
// (issue 19) a function called from one place stays a function here: ~200 B smaller with the
// IDE's flags (make -C firmware ide-size), room for onboard pointing's deadband lead
#pragma GCC optimize("no-inline-functions-called-once")
#include "format.h"

uint8_t fmt_u32(char* out, uint32_t v) {
  char tmp[10];
  uint8_t n = 0;
  do {
    tmp[n++] = (char)('0' + v % 10);
    v /= 10;
  } while (v);
  for (uint8_t i = 0; i < n; i++) out[i] = tmp[n - 1 - i];
  out[n] = 0;
  return n;
}

uint8_t fmt_i32(char* out, int32_t v) {
  if (v < 0) {
    out[0] = '-';
    return (uint8_t)(1 + fmt_u32(out + 1, (uint32_t)(-(v + 1)) + 1u));
  }
  return fmt_u32(out, (uint32_t)v);
}

uint8_t fmt_str(char* out, const char* s) {
  uint8_t n = 0;
  while (s[n]) {
    out[n] = s[n];
    n++;
  }
  out[n] = 0;
  return n;
}

uint8_t fmt_float(char* out, float x, uint8_t digits) {
  if (x != x) return fmt_str(out, "nan");
  if (x > 3.4028235e38f || x < -3.4028235e38f) return fmt_str(out, "inf");
  if (x > 4294967040.0f || x < -4294967040.0f) return fmt_str(out, "ovf");
  uint8_t n = 0;
  if (x < 0.0f) {
    out[n++] = '-';
    x = -x;
  }
  float rounding = 0.5f;
  for (uint8_t i = 0; i < digits; i++) rounding /= 10.0f;
  x += rounding;
  const uint32_t ip = (uint32_t)x;
  float rem = x - (float)ip;
  n += fmt_u32(out + n, ip);
  if (digits > 0) out[n++] = '.';
  while (digits-- > 0) {
    rem *= 10.0f;
    const uint8_t d = (uint8_t)rem;
    out[n++] = (char)('0' + d);
    rem -= (float)d;
  }
  out[n] = 0;
  return n;
}

void clock_init(Clock64* c) {
  c->sec = c->usec = c->last = 0;
  c->started = 0;
}

void clock_update(Clock64* c, uint32_t now_us) {
  // wrap-safe elapsed time since the previous update (< 71.6 min by contract)
  const uint32_t d = c->started ? now_us - c->last : now_us;
  c->started = 1;
  c->last = now_us;
  c->sec += d / 1000000UL;
  c->usec += d % 1000000UL;  // < 2e6: no overflow
  if (c->usec >= 1000000UL) {
    c->usec -= 1000000UL;
    c->sec++;
  }
}

uint8_t fmt_time(char* out, uint32_t sec, uint32_t usec) {
  if (sec == 0) return fmt_u32(out, usec);
  uint8_t n = fmt_u32(out, sec);
  char tmp[6];
  for (int8_t i = 5; i >= 0; i--) {
    tmp[i] = (char)('0' + usec % 10);
    usec /= 10;
  }
  for (uint8_t i = 0; i < 6; i++) out[n++] = tmp[i];
  out[n] = 0;
  return n;
}

uint8_t fmt_row(char* out, uint32_t sec, uint32_t usec, const int16_t raw[9], uint8_t mag_new) {
  uint8_t n = fmt_time(out, sec, usec);
  for (uint8_t i = 0; i < 9; i++) {
    out[n++] = ',';
    n += fmt_i32(out + n, raw[i]);
  }
  out[n++] = ',';
  out[n++] = mag_new ? '1' : '0';
  return (uint8_t)(n + fmt_str(out + n, "\r\n"));
}
