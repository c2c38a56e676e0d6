// The serial protocol of PROTOCOL.md: a byte-at-a-time parser that never acts on a half-received
// command, and the executor that turns a complete command into state changes and one reply line
// (formatting in format.h). Pure code: no Arduino headers, no floating point in the parser;
// host-tested and fuzzed (firmware/host/).
#ifndef BASECOMP_PROTOCOL_H
#define BASECOMP_PROTOCOL_H

#include <stdint.h>

#include "calib.h"
#include "config.h"
#include "format.h"  // Clock64 and the formatters, used with the replies
#include "pointing.h"

enum CmdType {
  CMD_NONE = 0,
  CMD_R,  // thesis read
  CMD_F,  // full-precision read
  CMD_I,  // identity
  CMD_Q,  // status
  CMD_U,  // joint angles (thesis)
  CMD_S,  // streaming rate
  CMD_V,  // acknowledgement mode
  CMD_O,  // orientation estimator selection (0 thesis Kalman filters, 1 onboard)
  CMD_T,  // onboard pointing target (protocol 2)
  CMD_P,  // onboard pointing status (protocol 2)
  CMD_K,  // calibration: read / write a field, store, restore the thesis's (protocol 3)
  CMD_H,  // (v3) heading source: 0 magnetometer, 1 gyrocompass (NMEA HDT)
  CMD_HDT,  // (v3) a valid NMEA 0183 $--HDT sentence: num[0].centi = heading (0.01 deg)
  CMD_ERR
};

enum ErrCode {
  ERR_NONE = 0,
  ERR_UNKNOWN = 1,
  ERR_NUMBER = 2,
  ERR_COUNT = 3,
  ERR_RANGE = 4,
  ERR_TIMEOUT = 5,
  ERR_LENGTH = 6,
  ERR_FAULT = 7,
  ERR_CHECKSUM = 8,  // (v3) a line's *hh does not match its bytes, or is malformed
  ERR_OVERRUN = 9    // (v3) received bytes were lost inside the line: discarded whole
};

// A decimal number token: sign, integer part (saturated at NUM_SATURATE), fraction != 0.
#define NUM_SATURATE 1000000L
struct Number {
  int32_t ip;  // signed integer part: exact truncation toward zero of the decimal value
  uint8_t frac_nonzero;
  int32_t centi;  // the value in hundredths, rounded half away from zero (exact, from the digits)
  int32_t mant;   // all the digits as an integer, signed (saturated at 999 999 999)
  uint8_t fdig;   // fraction digits: the value is mant / 10^fdig (K's floats)
};

struct Command {
  uint8_t type;    // CmdType
  char letter;     // command letter (or the offending byte for ERR_UNKNOWN, '?' if unprintable)
  uint8_t err;     // ErrCode when type == CMD_ERR
  uint8_t n;       // numbers parsed
  uint8_t sum;     // (v3) the line carried a valid *hh checksum: its reply carries one too
  Number num[4];
};

class Parser {
 public:
  Parser() { reset(); }
  void reset();
  // Call before feed() with the current time: reports (once) a command with arguments whose
  // EOL has not come within CMD_TIMEOUT_MS of its last byte, and ends a skip after that silence.
  bool poll(uint32_t now_ms, Command* out);
  // Feed one received byte; returns true when a command (or an error) is complete in *out.
  bool feed(uint8_t b, uint32_t now_ms, Command* out);
  // (v3) Call before feed() of a byte that received bytes were lost just before: the line
  // being received is discarded (E 9 <cmd> overrun, once per line; '?' between lines) and the
  // rest up to the next EOL is skipped. Returns true when *out holds that error.
  bool lost(uint32_t now_ms, Command* out);
  // For tests: 1 while a command is partly received.
  uint8_t busy() const { return state_ != ST_IDLE; }
  uint8_t length() const { return len_; }

 private:
  enum { ST_IDLE = 0, ST_LINE, ST_SKIP };
  void finish_line(Command* out);
  uint8_t state_;
  uint8_t len_;
  uint8_t unknown_run_;
  char letter_;
  uint32_t last_ms_;
  char buf_[LINE_MAX];
};

// What the loop knows, for the replies of R, F, Q.
struct Telemetry {
  uint32_t t_sec, t_usec;  // Clock64 time of the read the angles come from
  float roll, pitch, yaw;
  uint16_t flags;    // live fault flags (FLAG_*; 16 bits since protocol 3)
  uint16_t latched;  // flags seen since the previous Q (Q clears it)
  uint32_t loops, overruns, dt_us, dropped;
  uint32_t rx_lost;  // protocol 3, Q field 8: received bytes lost (issue 18's framing)
  uint32_t i2c_timeouts, i2c_nacks, bus_clears;  // protocol 3, Q fields 9-11 (i2c_counters())
  uint8_t mag_chip;  // MagChip (magnetometer.h) found at initialisation: I's mag= field
};

// Protocol state changed by commands.
struct ProtoState {
  uint8_t verbose;    // V1: acknowledge U
  uint8_t stream_hz;  // 0, 1, 2, 5, 10
  int8_t joint[3];    // applied joint angles (deg), always in [-90, 90]
  uint8_t joints_changed;  // set by a valid U; the caller clears it after moving the servos
  uint32_t clamps;    // joint values clamped since boot
  uint8_t estimator;  // O: 0 = the thesis's Kalman filters (default), 1 = onboard quaternion filter
  Pointing ob;         // onboard pointing (T / P, protocol 2)
  uint8_t store_pending;  // set by T and by a U that ends onboard mode: the caller writes EEPROM
  Calibration cal;        // protocol 3: the calibration in use (K; the EEPROM record at boot)
  uint8_t cal_default;    // 1: cal holds the compiled-in thesis values (flag CAL_DEFAULT)
  uint8_t cal_store_pending;  // set by K8: the caller writes the calibration record
  uint16_t hdt_cdeg;  // (v3) heading of the last valid HDT sentence, 0.01 deg (0..35999)
  uint8_t hdt_new;    // set by a valid HDT; the caller time-stamps it and clears it
};

void proto_state_init(ProtoState* s);
// Execute one complete command: apply it to *s (and *t for Q) and write its reply line (may be
// empty) NUL-terminated into out[REPLY_MAX]; returns the reply length.
uint8_t proto_execute(const Command* c, ProtoState* s, Telemetry* t, char* out);

#endif
