// Text formatting for the replies and stream rows (PROTOCOL.md), and the 64-bit microsecond
// clock they print. Pure code (no Arduino headers), the same bytes on the host and the AVR.
#ifndef BASECOMP_FORMAT_H
#define BASECOMP_FORMAT_H

#include <stdint.h>

// micros() unwrapped to 64 bits as seconds + microseconds (cheap to print on the AVR).
struct Clock64 {
  uint32_t sec, usec;  // time = sec * 1e6 + usec microseconds since boot
  uint32_t last;       // micros() at the previous update
  uint8_t started;
};
void clock_init(Clock64* c);
// Advance to micros() = now; call at least once every 71 minutes.
void clock_update(Clock64* c, uint32_t now_us);

// Formatters (NUL-terminated; return the number of characters written).
// Copy the NUL-terminated s.
uint8_t fmt_str(char* out, const char* s);
// Arduino Print::print(float, digits) algorithm: round half up at `digits`, "nan", "inf", "ovf".
uint8_t fmt_float(char* out, float x, uint8_t digits);
uint8_t fmt_u32(char* out, uint32_t v);
uint8_t fmt_i32(char* out, int32_t v);
// sec * 1e6 + usec in decimal, no leading zeros.
uint8_t fmt_time(char* out, uint32_t sec, uint32_t usec);
// One stream data row "t_us,ax,ay,az,gx,gy,gz,mx,my,mz,mag_new\r\n" (PROTOCOL.md "S";
// the row syntax of thesis_lib.data.recordings, format gy87-csv 1).
uint8_t fmt_row(char* out, uint32_t sec, uint32_t usec, const int16_t raw[9], uint8_t mag_new);

#endif
