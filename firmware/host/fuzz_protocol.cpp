// libFuzzer target for the serial protocol (parser + executor + servo mapping), built with
// clang++ -fsanitize=fuzzer,address,undefined by `make -C firmware host`.
//
// Input: a byte stream; byte 0xFF followed by one byte d advances the clock by d * 8 ms
// (so timeouts are exercised), byte 0xFE means "received bytes were lost here" (the UART
// driver's gap, uart0.h), every other byte is received on the serial line.
//
// Besides "no crash, no UB", every step is checked against a reference written here from
// PROTOCOL.md, independently of protocol.cpp: the fuzzer keeps its own copy of the bytes of the
// command line being received (from its letter to its EOL, with their times), tokenises it and
// converts each token with strtod(), and compares the parser's verdict with that (abort = a
// finding):
//   - U, S, V are executed only at an EOL byte, for a line received without a silence over
//     1000 ms and at most 40 characters long, whose tokens are all PROTOCOL.md numbers in the
//     right count; every such line IS executed (or, for S/V, rejected only as out of range);
//   - a U applies trunc(x) clamped to [-90, 90] for each of its three numbers x (strtod), so a
//     half-received, truncated, garbled or overlong U never moves a servo; every applied joint
//     angle is in [-90, 90] and its pulse in [544, 2400] us;
//   - a T (protocol 2) likewise: executed only when complete, in time and well formed, with
//     two numbers whose values rounded to 0.01 are within [-180, 180] and [-90, 90]; it then
//     holds exactly those hundredths (checked against strtod within half a hundredth) and is in
//     onboard mode; a U leaves onboard mode; P, like R F I Q, changes nothing;
//   - a timeout error comes exactly when a line has seen more than 1000 ms of silence;
//   - a length error exactly at the 40th character after the letter;
//   - (v3) a line with a '*' executes only when the '*' is followed by exactly two hex digits
//     and the EOL, equal to the XOR of the letter and the bytes before the '*' (else E 8), and
//     its reply then ends in the reply's own valid "*hh"; other replies carry no '*';
//   - (v3) bytes lost inside a line discard it with one E 9 (or '?' between lines) and the
//     rest up to the EOL (or 1000 ms of silence) is skipped: a spliced line never executes;
//   - (v3, issue 19) H like V and O (0 or 1: the heading source); a '$' line (NMEA 0183) is
//     taken as a heading only when its "*hh" (XOR of the bytes between '$' and '*') is right,
//     its address is two characters (not a proprietary 'P...') and "HDT", and exactly the two
//     fields "<deg>,T" follow with 0 <= deg < 360 (strtod): then the hundredths held are
//     deg's within half a hundredth (mod 360); another sentence type is ignored (no reply);
//     everything else is E 8 / E 3 / E 2 / E 4 with letter '$', and changes nothing;
//   - a reply fits its buffer, is one whole line ("\r\n" at the end, no other CR/LF) and is
//     printable ASCII; errors and read commands change no state.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "config.h"
#include "protocol.h"
#include "servo_map.h"

#define CHECK(cond)                \
  do {                             \
    if (!(cond)) __builtin_trap(); \
  } while (0)

static void check_reply(const char* r, uint8_t n) {
  CHECK(n < REPLY_MAX);
  CHECK(r[n] == 0);
  if (n == 0) return;
  CHECK(n >= 3 && r[n - 2] == '\r' && r[n - 1] == '\n');
  for (uint8_t i = 0; i + 2 < n; i++) CHECK(r[i] >= 32 && r[i] < 127);
}

// ---- the reference: PROTOCOL.md "Commands", written without looking at protocol.cpp --------

// One <num>: optional sign, digits with at most one '.', at least one digit, <= 10 characters.
// Its value comes from strtod (exact enough: <= 9 significant digits in a double).
static bool ref_number(const char* tok, size_t len, double* value) {
  if (len == 0 || len > 10) return false;
  char buf[16];
  std::memcpy(buf, tok, len);
  buf[len] = 0;
  int digits = 0, points = 0;
  for (size_t i = 0; i < len; i++) {
    const char c = buf[i];
    if (c >= '0' && c <= '9') {
      digits++;
    } else if (c == '.') {
      points++;
    } else if (!((c == '+' || c == '-') && i == 0)) {
      return false;
    }
  }
  if (digits == 0 || points > 1) return false;
  char* end = nullptr;
  *value = std::strtod(buf, &end);
  return end == buf + len;
}

enum RefVerdict { REF_OK, REF_NUMBER, REF_COUNT, REF_CHECKSUM, REF_RANGE };

static int ref_hex(uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Tokenise a line (the bytes after the letter, EOL excluded) at spaces, tabs and commas; an
// optional "*hh" (NMEA-style XOR of the letter and the bytes before the '*') ends it.
// need < 0: K, which takes 1 or 4 numbers
static int g_ref_n;  // tokens of the last ref_line

static RefVerdict ref_line(char letter, const uint8_t* line, size_t len, int need,
                           double vals[4], bool* summed) {
  *summed = false;
  const uint8_t* star = (const uint8_t*)std::memchr(line, '*', len);
  if (star) {
    const size_t k = (size_t)(star - line);
    if (k + 3 != len || ref_hex(line[k + 1]) < 0 || ref_hex(line[k + 2]) < 0) return REF_CHECKSUM;
    unsigned x = (uint8_t)letter;
    for (size_t m = 0; m < k; m++) x ^= line[m];
    if (x != (unsigned)(ref_hex(line[k + 1]) * 16 + ref_hex(line[k + 2]))) return REF_CHECKSUM;
    len = k;
    *summed = true;
  }
  int n = 0;
  bool bad_number = false;
  size_t i = 0;
  while (i < len) {
    if (line[i] == ' ' || line[i] == '\t' || line[i] == ',') {
      i++;
      continue;
    }
    const size_t start = i;
    while (i < len && line[i] != ' ' && line[i] != '\t' && line[i] != ',') i++;
    double v = 0;
    if (!ref_number((const char*)line + start, i - start, &v)) bad_number = true;
    if (n < 4) vals[n] = v;
    n++;
  }
  g_ref_n = n;
  if (bad_number) return REF_NUMBER;  // PROTOCOL.md: a bad number is reported before the count
  if (need < 0) return (n == 1 || n == 4) ? REF_OK : REF_COUNT;
  return n == need ? REF_OK : REF_COUNT;
}

// (v3) An NMEA sentence ("$" excluded): REF_OTHER for a valid sentence that is not an HDT.
static const int REF_OTHER = 100;
static int ref_nmea(const uint8_t* line, size_t len, double* deg) {
  const uint8_t* star = (const uint8_t*)std::memchr(line, '*', len);
  if (!star) return REF_CHECKSUM;  // required
  const size_t k = (size_t)(star - line);
  if (k + 3 != len || ref_hex(line[k + 1]) < 0 || ref_hex(line[k + 2]) < 0) return REF_CHECKSUM;
  unsigned x = 0;
  for (size_t m = 0; m < k; m++) x ^= line[m];
  if (x != (unsigned)(ref_hex(line[k + 1]) * 16 + ref_hex(line[k + 2]))) return REF_CHECKSUM;
  len = k;
  const uint8_t* c1 = (const uint8_t*)std::memchr(line, ',', len);
  const size_t a = c1 ? (size_t)(c1 - line) : len;
  if (a != 5 || line[0] == 'P' || std::memcmp(line + 2, "HDT", 3) != 0) return REF_OTHER;
  if (!c1) return REF_COUNT;
  // the fields after the address: exactly "<deg>" and "T"
  const uint8_t* rest = c1 + 1;
  const size_t rlen = len - (size_t)(rest - line);
  const uint8_t* c2 = (const uint8_t*)std::memchr(rest, ',', rlen);
  if (!c2 || (size_t)(c2 - rest) + 2 != rlen || c2[1] != 'T') return REF_COUNT;
  double vals[4];
  bool summed;
  // the heading field: one PROTOCOL.md number (tokens as for every command)
  const RefVerdict v = ref_line('$', rest, (size_t)(c2 - rest), 1, vals, &summed);
  if (v != REF_OK) return v;
  *deg = vals[0];
  return (vals[0] < 0.0 || vals[0] >= 360.0) ? REF_RANGE : REF_OK;
}

static int32_t ref_joint(double x) {
  const double t = std::trunc(x);  // int(theta): toward zero
  return t < -90.0 ? -90 : t > 90.0 ? 90 : (int32_t)t;
}

// A reply's "*hh" (v3): present and right exactly when the command line carried a valid one.
static void check_reply_sum(const char* r, uint8_t n, bool want) {
  if (!want || n == 0) {  // ('*' can appear as the byte named by "E 1 * unknown")
    CHECK(n < 5 || r[n - 5] != '*');
    return;
  }
  const char* star = r + n - 5;
  CHECK(*star == '*' && std::memchr(r, '*', (size_t)(n - 5)) == nullptr);
  unsigned x = 0;
  for (const char* q = r; q < star; q++) x ^= (uint8_t)*q;
  CHECK((unsigned)(ref_hex((uint8_t)star[1]) * 16 + ref_hex((uint8_t)star[2])) == x);
  CHECK(!(star[1] >= 'a' && star[1] <= 'f') && !(star[2] >= 'a' && star[2] <= 'f'));
}

struct RefLine {
  bool skip = false;  // the parser must be skipping up to an EOL (after E 6 or E 9)
  bool open = false;  // a U/S/V line is being received (from its letter to its EOL)
  char letter = 0;
  uint8_t bytes[64];
  size_t len = 0;
  uint32_t last_ms = 0;
};

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Parser p;
  ProtoState s;
  proto_state_init(&s);
  Telemetry t;
  std::memset(&t, 0, sizeof t);
  t.roll = -3.14159f;
  t.pitch = 1.0e30f;  // extreme values must still format into the buffer
  t.yaw = -4.0e9f;
  t.t_sec = 0xFFFFFFFFu;
  t.t_usec = 999999u;
  t.loops = t.overruns = t.dt_us = t.dropped = 0xFFFFFFFFu;
  // sometimes a sensor fault (HMC_NACK: R answers E 7), sometimes an overrun (not a fault)
  t.flags = size ? (uint8_t)(data[0] & (FLAG_HMC_NACK | FLAG_OVERRUN)) : 0;
  char reply[REPLY_MAX + 8];
  uint32_t now = 0;
  Command c;
  RefLine ref;
  for (size_t i = 0; i < size; i++) {
    if (data[i] == 0xFF && i + 1 < size) {
      now += (uint32_t)data[++i] * 8u;
      const bool fired = p.poll(now, &c);
      // a line with arguments times out exactly after more than 1000 ms of silence
      CHECK(fired == (ref.open && now - ref.last_ms > CMD_TIMEOUT_MS));
      if (ref.skip && now - ref.last_ms > CMD_TIMEOUT_MS) ref.skip = false;  // silence ends it
      if (fired) {
        CHECK(c.type == CMD_ERR && c.err == ERR_TIMEOUT && c.letter == ref.letter);
        ref.open = false;
        const ProtoState before = s;
        check_reply(reply, proto_execute(&c, &s, &t, reply));
        CHECK(std::memcmp(&before, &s, sizeof s) == 0);
      }
      continue;
    }
    if (data[i] == 0xFE) {  // received bytes were lost before the next byte
      const bool fired = p.lost(now, &c);
      CHECK(fired == !ref.skip);  // one E 9 per damaged line
      if (fired) {
        CHECK(c.type == CMD_ERR && c.err == ERR_OVERRUN && c.letter == (ref.open ? ref.letter : '?'));
        const ProtoState before = s;
        const uint8_t n = proto_execute(&c, &s, &t, reply);
        check_reply(reply, n);
        check_reply_sum(reply, n, false);
        CHECK(std::memcmp(&before, &s, sizeof s) == 0);
      }
      ref.open = false;
      ref.skip = true;
      ref.last_ms = now;
      CHECK(p.busy());
      continue;
    }
    const uint8_t b = data[i];
    const bool was_busy = p.busy();
    const bool got = p.feed(b, now, &c);
    const bool eol = b == '\r' || b == '\n';
    if (!got) {
      CHECK(p.length() < LINE_MAX);
      if (ref.skip) {  // skipped: up to an EOL
        CHECK(p.busy() == !eol);
        if (eol) ref.skip = false;
      } else if (!was_busy && p.busy()) {  // a command with arguments starts at its letter
        CHECK(b == 'U' || b == 'S' || b == 'V' || b == 'T' || b == 'O' || b == 'K' || b == 'H' ||
              b == '$');
        ref.open = true;
        ref.letter = (char)b;
        ref.len = 0;
      } else if (ref.open) {
        CHECK(was_busy && p.busy());      // a line is never dropped without an error
        CHECK(!eol);                      // an EOL always completes the line
        CHECK(ref.len < sizeof ref.bytes);
        ref.bytes[ref.len++] = b;
        CHECK(ref.len < LINE_MAX);        // the 40th character must have been refused
      }
      if (ref.open || ref.skip) ref.last_ms = now;
      continue;
    }

    // A command (or an error) is complete: compare with the reference.
    double vals[4] = {0, 0, 0, 0};
    bool summed = false;
    CHECK(!ref.skip);  // nothing completes while a line is skipped
    if (ref.open && eol && ref.letter == '$') {  // (v3) an NMEA sentence
      CHECK(c.letter == '$');
      double deg = 0;
      const int v = ref_nmea(ref.bytes, ref.len, &deg);
      vals[0] = deg;
      if (v == REF_OK) CHECK(c.type == CMD_HDT);
      else if (v == REF_OTHER) CHECK(c.type == CMD_NONE);
      else CHECK(c.type == CMD_ERR && ((v == REF_CHECKSUM && c.err == ERR_CHECKSUM) ||
                                       (v == REF_COUNT && c.err == ERR_COUNT) ||
                                       (v == REF_NUMBER && c.err == ERR_NUMBER) ||
                                       (v == REF_RANGE && c.err == ERR_RANGE)));
      ref.open = false;
    } else if (c.type == CMD_U || c.type == CMD_S || c.type == CMD_V || c.type == CMD_T ||
        c.type == CMD_O || c.type == CMD_K || c.type == CMD_H ||
        (c.type == CMD_ERR && (c.err == ERR_NUMBER || c.err == ERR_COUNT ||
                               c.err == ERR_RANGE || c.err == ERR_CHECKSUM))) {
      CHECK(ref.open && eol && c.letter == ref.letter);
      const RefVerdict v = ref_line(
          ref.letter, ref.bytes, ref.len,
          ref.letter == 'U' ? 3 : ref.letter == 'T' ? 2 : ref.letter == 'K' ? -1 : 1, vals, &summed);
      if (c.type == CMD_ERR && c.err == ERR_CHECKSUM) CHECK(v == REF_CHECKSUM);
      else if (c.type == CMD_ERR && c.err == ERR_NUMBER) CHECK(v == REF_NUMBER);
      else if (c.type == CMD_ERR && c.err == ERR_COUNT) CHECK(v == REF_COUNT);
      else CHECK(v == REF_OK);  // executed, or S/V with a well-formed value out of range
      ref.open = false;
    } else if (c.type == CMD_ERR && c.err == ERR_LENGTH) {
      CHECK(ref.open && !eol && ref.len == LINE_MAX - 1);  // letter + 39 fit, the 40th not
      ref.open = false;
      ref.skip = true;
      ref.last_ms = now;  // the refused 40th byte was received now: the silence starts here
    } else {  // R F I Q P and unknown bytes come only between lines
      CHECK(!ref.open && !was_busy);
      CHECK(c.type != CMD_ERR || c.err == ERR_UNKNOWN);
    }
    if (c.type == CMD_ERR && c.err == ERR_RANGE) {
      const bool integral = vals[0] == std::trunc(vals[0]);
      if (ref.letter == 'S') {
        CHECK(!(integral && (vals[0] == 0 || vals[0] == 1 || vals[0] == 2 || vals[0] == 5 ||
                             vals[0] == 10)));
      } else if (ref.letter == 'K') {  // the field: 0..9 alone, 0..7 with three values
        CHECK(!(integral && vals[0] >= 0 && vals[0] <= (g_ref_n == 4 ? 7 : 9)));
      } else if (ref.letter == '$') {  // checked by ref_nmea above
      } else if (ref.letter == 'T') {  // out of range after rounding to 0.01 (margin: rounding)
        CHECK(std::fabs(vals[0]) > 180.004999 || std::fabs(vals[1]) > 90.004999);
      } else {
        CHECK(!(integral && (vals[0] == 0 || vals[0] == 1)));
      }
    }

    const ProtoState before = s;
    std::memset(reply, 0x55, sizeof reply);
    const uint8_t n = proto_execute(&c, &s, &t, reply);
    check_reply(reply, n);
    check_reply_sum(reply, n, summed && !(c.type == CMD_ERR && c.err == ERR_CHECKSUM));
    CHECK(reply[REPLY_MAX] == 0x55);  // nothing written past the buffer
    if (c.type == CMD_U) {
      for (int k = 0; k < 3; k++) {
        CHECK(s.joint[k] == ref_joint(vals[k]));
        CHECK(s.joint[k] >= JOINT_MIN && s.joint[k] <= JOINT_MAX);
        const uint16_t us = servo_pulse_us(s.joint[k]);
        CHECK(us >= SERVO_MIN_US && us <= SERVO_MAX_US);
      }
      CHECK(s.joints_changed == 1);
      CHECK(s.ob.active == 0);  // a U returns to host mode
      s.joints_changed = 0;
      s.store_pending = 0;
    } else if (c.type == CMD_T) {
      CHECK(s.ob.active == 1 && s.store_pending == 1);
      CHECK(std::fabs(s.ob.yaw_cdeg - vals[0] * 100.0) <= 0.5 + 1e-6);
      CHECK(std::fabs(s.ob.elev_cdeg - vals[1] * 100.0) <= 0.5 + 1e-6);
      CHECK(s.ob.yaw_cdeg >= -18000 && s.ob.yaw_cdeg <= 18000);
      CHECK(s.ob.elev_cdeg >= -9000 && s.ob.elev_cdeg <= 9000);
      // the reply names exactly the accepted hundredths
      char want[40];
      std::snprintf(want, sizeof want, "T %s%d.%02d %s%d.%02d\r\n", s.ob.yaw_cdeg < 0 ? "-" : "",
                    std::abs(s.ob.yaw_cdeg) / 100, std::abs(s.ob.yaw_cdeg) % 100,
                    s.ob.elev_cdeg < 0 ? "-" : "", std::abs(s.ob.elev_cdeg) / 100,
                    std::abs(s.ob.elev_cdeg) % 100);
      // (a checksummed T's reply carries its "*hh" before the CR LF: checked above)
      const size_t wl = std::strlen(want) - 2;
      CHECK(std::strncmp(reply, want, wl) == 0 && (reply[wl] == '\r' || (summed && reply[wl] == '*')));
      s.store_pending = 0;
    } else if (c.type == CMD_S) {
      CHECK(s.stream_hz == vals[0]);
      CHECK(s.stream_hz == 0 || s.stream_hz == 1 || s.stream_hz == 2 || s.stream_hz == 5 ||
            s.stream_hz == 10);
    } else if (c.type == CMD_V) {
      CHECK(s.verbose == vals[0] && s.verbose <= 1);
    } else if (c.type == CMD_O) {
      CHECK(s.estimator == vals[0] && s.estimator <= 1);
    } else if (c.type == CMD_H) {  // (v3) the heading source, kept in the calibration
      CHECK(s.cal.heading_src == (float)vals[0] && (vals[0] == 0 || vals[0] == 1));
      CHECK(reply[0] == 'H' && reply[2] == (char)('0' + (int)vals[0]));
    } else if (c.type == CMD_HDT) {  // (v3) the heading in hundredths, mod 360
      CHECK(s.hdt_new == 1 && n == 0 && s.hdt_cdeg < 36000);
      double d = std::fabs(s.hdt_cdeg - vals[0] * 100.0);
      if (d > 18000) d = 36000 - d;
      CHECK(d <= 0.5 + 1e-6);
      s.hdt_new = 0;
      ProtoState b2 = before;
      b2.hdt_cdeg = s.hdt_cdeg;
      CHECK(std::memcmp(&b2, &s, sizeof s) == 0);
    } else if (c.type == CMD_K) {
      const int field = (int)vals[0];
      CHECK(field >= 0 && field <= 9 && (c.n == 1 || field <= 7));
      if (c.n == 4) {
        const double lim = (field == 0 || field == 2 || field == 3) ? 32768.0 : 100.0;
        const bool in_range = std::fabs(vals[1]) <= lim && std::fabs(vals[2]) <= lim &&
                              std::fabs(vals[3]) <= lim;
        if (!in_range) {  // E 4 K range: nothing changed
          CHECK(std::strncmp(reply, "E 4 K range", 11) == 0);
          CHECK(std::memcmp(&before, &s, sizeof s) == 0);
        } else {
          const float* f = calib_field(&s.cal, (uint8_t)field);
          for (int k = 0; k < 3; k++)
            CHECK(std::fabs(f[k] - vals[k + 1]) <= 1e-6 * std::fabs(vals[k + 1]) + 1e-9);
          CHECK(s.cal_default == 0 && reply[0] == 'K');
        }
      } else if (field == 8) {
        CHECK(s.cal_store_pending == 1);
        s.cal_store_pending = 0;
      } else if (field == 9) {
        Calibration th;
        calib_thesis(&th);
        CHECK(std::memcmp(&th, &s.cal, sizeof th) == 0 && s.cal_default == 1);
      } else {
        CHECK(std::memcmp(&before, &s, sizeof s) == 0);  // a read
      }
    } else {
      // errors and read-only commands change nothing
      CHECK(std::memcmp(&before, &s, sizeof s) == 0);
    }
    for (int k = 0; k < 3; k++) CHECK(s.joint[k] >= JOINT_MIN && s.joint[k] <= JOINT_MAX);
  }
  return 0;
}
