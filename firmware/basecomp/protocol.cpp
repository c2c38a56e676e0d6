#include "size_opt.h"  // first: the size options (size_opt.h)
#include "protocol.h"

#include "format.h"

#include "magnetometer.h"
#include "servo_map.h"

// The I reply is built from config.h, so it cannot drift from the build's constants.
#define STR_(x) #x
#define STR(x) STR_(x)

static bool is_eol(uint8_t b) { return b == '\r' || b == '\n'; }
static bool is_sep(char c) { return c == ' ' || c == '\t' || c == ','; }

void Parser::reset() {
  state_ = ST_IDLE;
  len_ = 0;
  unknown_run_ = 0;
  letter_ = 0;
  last_ms_ = 0;
}

static void set_error(Command* out, char letter, uint8_t err) {
  out->type = CMD_ERR;
  out->letter = letter;
  out->err = err;
  out->n = 0;
  out->sum = 0;
}

bool Parser::lost(uint32_t now_ms, Command* out) {
  const uint8_t was = state_;
  unknown_run_ = 0;
  last_ms_ = now_ms;  // the skip ends at an EOL or after CMD_TIMEOUT_MS of silence
  state_ = ST_SKIP;  // the rest of the line (or of a line whose start was lost) is skipped
  len_ = 0;
  if (was == ST_SKIP) return false;  // that line's error was already reported
  set_error(out, was == ST_LINE ? letter_ : '?', ERR_OVERRUN);
  return true;
}

bool Parser::poll(uint32_t now_ms, Command* out) {
  if (state_ == ST_IDLE || (uint32_t)(now_ms - last_ms_) <= CMD_TIMEOUT_MS) return false;
  const uint8_t was = state_;
  state_ = ST_IDLE;
  len_ = 0;
  if (was == ST_SKIP) return false;  // the error of that line was already reported
  set_error(out, letter_, ERR_TIMEOUT);
  return true;
}

bool Parser::feed(uint8_t b, uint32_t now_ms, Command* out) {
  if (state_ == ST_LINE) {
    last_ms_ = now_ms;
    if (is_eol(b)) {
      finish_line(out);
      state_ = ST_IDLE;
      len_ = 0;
      return true;
    }
    if (len_ + 1 >= LINE_MAX) {  // letter + LINE_MAX - 1 characters: one too many
      set_error(out, letter_, ERR_LENGTH);
      state_ = ST_SKIP;
      len_ = 0;
      return true;
    }
    buf_[len_++] = (char)b;
    return false;
  }
  if (state_ == ST_SKIP) {
    last_ms_ = now_ms;
    if (is_eol(b)) state_ = ST_IDLE;
    return false;
  }
  // ST_IDLE
  switch (b) {
    case '\r':
    case '\n':
      unknown_run_ = 0;
      return false;
    case ' ':
    case '\t':
      return false;
    case 'a':  // the handshake byte, accepted and ignored after the handshake
      unknown_run_ = 0;
      return false;
    case 'R':
    case 'F':
    case 'I':
    case 'Q':
    case 'P':
      unknown_run_ = 0;
      out->type = b == 'R' ? CMD_R : b == 'F' ? CMD_F : b == 'I' ? CMD_I : b == 'Q' ? CMD_Q : CMD_P;
      out->letter = (char)b;
      out->err = ERR_NONE;
      out->n = 0;
      out->sum = 0;
      return true;
    case 'U':
    case 'S':
    case 'V':
    case 'O':
    case 'T':
    case 'K':
    case 'H':
    case '$':  // (v3) an NMEA 0183 sentence (a gyrocompass's HDT)
      unknown_run_ = 0;
      state_ = ST_LINE;
      letter_ = (char)b;
      len_ = 0;
      last_ms_ = now_ms;
      return false;
    default:
      if (unknown_run_) return false;  // one error for a run of unknown bytes
      unknown_run_ = 1;
      set_error(out, (b > 32 && b < 127) ? (char)b : '?', ERR_UNKNOWN);
      return true;
  }
}

// Parse one number token of length len: [+-]? (digits [. digits*] | . digits+), <= NUM_MAX chars.
static bool parse_number(const char* s, uint8_t len, Number* out) {
  if (len == 0 || len > NUM_MAX) return false;
  out->fdig = 0;
  uint8_t i = 0;
  bool neg = false;
  if (s[0] == '+' || s[0] == '-') {
    neg = s[0] == '-';
    i = 1;
  }
  int32_t ip = 0, mant = 0;
  uint8_t digits = 0, frac_nonzero = 0, point = 0, fdigits = 0, frac2 = 0, round_up = 0;
  for (; i < len; i++) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      digits++;
      if (mant < 100000000L) {
        mant = mant * 10 + (c - '0');
        if (point) out->fdig++;
      } else if (!point) {
        mant = 999999999L;  // > 9 integer digits: saturated (K rejects it as out of range)
      }
      if (point) {
        if (c != '0') frac_nonzero = 1;
        // hundredths: the first two fraction digits, rounded half away from zero by the third
        if (fdigits < 2) frac2 = (uint8_t)(frac2 * 10 + (c - '0'));
        else if (fdigits == 2) round_up = c >= '5';
        if (fdigits < 3) fdigits++;
      } else {
        ip = ip * 10 + (c - '0');
        if (ip > NUM_SATURATE) ip = NUM_SATURATE;
      }
    } else if (c == '.' && !point) {
      point = 1;
    } else {
      return false;
    }
  }
  if (digits == 0) return false;
  out->mant = neg ? -mant : mant;
  if (fdigits == 1) frac2 = (uint8_t)(frac2 * 10);
  const int32_t centi = ip * 100 + frac2 + round_up;  // ip <= 1e6: fits
  out->ip = neg ? -ip : ip;
  out->frac_nonzero = frac_nonzero;
  out->centi = neg ? -centi : centi;
  return true;
}

static int8_t hex_digit(char c) {
  if (c >= '0' && c <= '9') return (int8_t)(c - '0');
  if (c >= 'A' && c <= 'F') return (int8_t)(c - 'A' + 10);
  if (c >= 'a' && c <= 'f') return (int8_t)(c - 'a' + 10);
  return -1;
}

void Parser::finish_line(Command* out) {
  // K takes 1 (read, store, restore) or 4 numbers (write a field)
  const uint8_t need = letter_ == 'U' ? 3 : letter_ == 'T' ? 2 : letter_ == 'K' ? 4 : 1;
  const uint8_t nmea = letter_ == '$';  // (v3) an NMEA 0183 sentence (nmea_hdt.h)
  // (v3) an optional NMEA-style checksum: '*' and two hex digits, last before the EOL, equal
  // to the XOR of the letter and every byte before the '*'
  uint8_t len = len_, sum = 0;
  for (uint8_t k = 0; k < len_; k++) {
    if (buf_[k] != '*') continue;
    const int8_t hi = k + 3 == len_ ? hex_digit(buf_[k + 1]) : -1;
    const int8_t lo = k + 3 == len_ ? hex_digit(buf_[k + 2]) : -1;
    uint8_t x = nmea ? 0 : (uint8_t)letter_;  // NMEA: the bytes between '$' and '*'
    for (uint8_t m = 0; m < k; m++) x ^= (uint8_t)buf_[m];
    if (hi < 0 || lo < 0 || x != (uint8_t)(hi * 16 + lo)) {
      set_error(out, letter_, ERR_CHECKSUM);
      return;
    }
    len = k;
    sum = 1;
    break;
  }
  uint8_t n = 0, i = 0, bad_count = 0;
  if (nmea) {  // "<talker 2>HDT,<deg>,T": the checksum is required; other sentences are ignored
    if (!sum) {
      set_error(out, '$', ERR_CHECKSUM);
      return;
    }
    sum = 0;  // no reply to a valid sentence; an error reply carries no checksum
    out->type = CMD_NONE;
    out->letter = '$';
    out->err = ERR_NONE;
    out->n = 0;
    out->sum = 0;
    uint8_t k = 0;
    while (k < len && buf_[k] != ',') k++;
    // not HDT (a talker starting with P is a proprietary sentence, $P<maker>...): ignored
    if (k != 5 || buf_[0] == 'P' || buf_[2] != 'H' || buf_[3] != 'D' || buf_[4] != 'T') return;
    // the last field must be "T" (true), the one between the commas the heading
    for (k = 6; k < len; k++)
      if (buf_[k] == ',') {
        if (k + 2 != len || buf_[k + 1] != 'T') {
          set_error(out, '$', ERR_COUNT);
          return;
        }
        len = k;
        i = 6;
        break;
      }
    if (i != 6) {  // no second field
      set_error(out, '$', ERR_COUNT);
      return;
    }
  }
  while (i < len) {
    while (i < len && is_sep(buf_[i])) i++;
    if (i >= len) break;
    uint8_t start = i;
    while (i < len && !is_sep(buf_[i])) i++;
    Number num;
    if (!parse_number(buf_ + start, (uint8_t)(i - start), &num)) {
      set_error(out, letter_, ERR_NUMBER);
      out->sum = sum;
      return;
    }
    if (n < 4) {
      out->num[n] = num;
    } else {
      bad_count = 1;
    }
    if (n < 255) n++;
  }
  if (bad_count || (n != need && !(letter_ == 'K' && n == 1))) {
    set_error(out, letter_, ERR_COUNT);
    out->sum = sum;
    return;
  }
  out->n = n;
  out->letter = letter_;
  out->err = ERR_NONE;
  out->sum = sum;
  if (nmea) {  // heading in [0, 360) deg after rounding to 0.01 (359.995 -> 0)
    const Number v = out->num[0];
    if (v.centi >= 0 && v.mant >= 0 && v.ip < 360) {
      out->num[0].centi = v.centi >= 36000 ? 0 : v.centi;
      out->type = CMD_HDT;
      return;
    }
    set_error(out, '$', ERR_RANGE);
    return;
  }
  if (letter_ == 'U') {
    out->type = CMD_U;
    return;
  }
  if (letter_ == 'T') {  // yaw_e in [-180, 180], elevation in [-90, 90] (after rounding to 0.01)
    const int32_t y = out->num[0].centi, e = out->num[1].centi;
    if (y >= -T_YAW_MAX_CDEG && y <= T_YAW_MAX_CDEG && e >= -T_ELEV_MAX_CDEG &&
        e <= T_ELEV_MAX_CDEG) {
      out->type = CMD_T;
      return;
    }
    set_error(out, letter_, ERR_RANGE);
    out->sum = sum;
    return;
  }
  const Number v = out->num[0];
  const bool integral = !v.frac_nonzero;
  if (letter_ == 'K') {  // field 0..7 (8 store, 9 restore: alone); values within the field's limit
    if (integral && v.ip >= 0 && v.ip <= (n == 1 ? 9 : 7)) {
      out->type = CMD_K;
      return;
    }
  } else
  if (letter_ == 'S') {
    if (integral && (v.ip == 0 || v.ip == 1 || v.ip == 2 || v.ip == 5 || v.ip == 10)) {
      out->type = CMD_S;
      return;
    }
  } else {  // 'V', 'O' and 'H': 0 or 1
    if (integral && (v.ip == 0 || v.ip == 1)) {
      out->type = letter_ == 'O' ? CMD_O : letter_ == 'H' ? CMD_H : CMD_V;
      return;
    }
  }
  set_error(out, letter_, ERR_RANGE);
  out->sum = sum;
}

// ------------------------------------------------------------------------------------------
// Executor
// ------------------------------------------------------------------------------------------

void proto_state_init(ProtoState* s) {
  s->verbose = 0;
  s->stream_hz = 0;
  s->joint[0] = s->joint[1] = s->joint[2] = 0;
  s->joints_changed = 0;
  s->clamps = 0;
  s->estimator = 0;
  pointing_init(&s->ob);
  s->store_pending = 0;
  calib_thesis(&s->cal);
  s->cal_default = 1;
  s->cal_store_pending = 0;
  s->hdt_cdeg = 0;
  s->hdt_new = 0;
}

static uint8_t fmt_error(char* out, char letter, uint8_t err);

static float number_value(const Number* v) {
  float p = 1.0f;
  for (uint8_t i = 0; i < v->fdig; i++) p *= 10.0f;
  return (float)v->mant / p;
}

// K (protocol 3): "K <field> <a> <b> <c>" for a read or a write, "K 8" (store), "K 9" (restore).
static uint8_t exec_k(const Command* c, ProtoState* s, char* out) {
  const uint8_t field = (uint8_t)c->num[0].ip;
  if (c->n == 4) {
    float v[3];
    const float lim = calib_field_limit(field);
    for (uint8_t i = 0; i < 3; i++) {
      v[i] = number_value(&c->num[i + 1]);
      if (!(v[i] <= lim && v[i] >= -lim)) return fmt_error(out, 'K', ERR_RANGE);
    }
    float* f = calib_field(&s->cal, field);
    for (uint8_t i = 0; i < 3; i++) f[i] = v[i];
    s->cal_default = 0;
  } else if (field == 8) {
    s->cal_store_pending = 1;
  } else if (field == 9) {
    calib_thesis(&s->cal);
    s->cal_default = 1;
  }
  uint8_t n = fmt_str(out, "K ");
  out[n++] = (char)('0' + field);
  if (field < 8) {
    const float* f = calib_field(&s->cal, field);
    for (uint8_t i = 0; i < 3; i++) {
      out[n++] = ' ';
      n += fmt_float(out + n, f[i], calib_field_digits(field));
    }
  }
  return (uint8_t)(n + fmt_str(out + n, "\r\n"));
}

// A value in hundredths as a decimal with 2 digits: -1234 -> "-12.34".
static uint8_t fmt_cdeg(char* out, int32_t c) {
  uint8_t n = 0;
  if (c < 0) {
    out[n++] = '-';
    c = -c;
  }
  n += fmt_u32(out + n, (uint32_t)c / 100u);
  out[n++] = '.';
  out[n++] = (char)('0' + (uint32_t)c / 10u % 10u);
  out[n++] = (char)('0' + (uint32_t)c % 10u);
  out[n] = 0;
  return n;
}

static const float RAD_TO_DEG_F = 57.2957795130823f;

static const char* err_name(uint8_t e) {
  switch (e) {
    case ERR_UNKNOWN: return "unknown";
    case ERR_NUMBER: return "number";
    case ERR_COUNT: return "count";
    case ERR_RANGE: return "range";
    case ERR_TIMEOUT: return "timeout";
    case ERR_LENGTH: return "length";
    case ERR_CHECKSUM: return "checksum";
    case ERR_OVERRUN: return "overrun";
    default: return "fault";
  }
}

static uint8_t fmt_error(char* out, char letter, uint8_t err) {
  uint8_t n = fmt_str(out, "E ");
  out[n++] = (char)('0' + err);
  out[n++] = ' ';
  out[n++] = letter;
  out[n++] = ' ';
  n += fmt_str(out + n, err_name(err));
  return (uint8_t)(n + fmt_str(out + n, "\r\n"));
}

static uint8_t execute(const Command* c, ProtoState* s, Telemetry* t, char* out);

static char hex_char(uint8_t v) { return (char)(v < 10 ? '0' + v : 'A' + v - 10); }

uint8_t proto_execute(const Command* c, ProtoState* s, Telemetry* t, char* out) {
  uint8_t n = execute(c, s, t, out);
  if (c->sum && n >= 2) {  // (v3) a checksummed line's reply: "...*hh\r\n", XOR up to the '*'
    uint8_t x = 0;
    n = (uint8_t)(n - 2);
    for (uint8_t i = 0; i < n; i++) x ^= (uint8_t)out[i];
    out[n++] = '*';
    out[n++] = hex_char(x >> 4);
    out[n++] = hex_char(x & 15);
    n = (uint8_t)(n + fmt_str(out + n, "\r\n"));
  }
  return n;
}

static uint8_t execute(const Command* c, ProtoState* s, Telemetry* t, char* out) {
  uint8_t n = 0;
  out[0] = 0;
  switch (c->type) {
    case CMD_R:
      if (t->flags & FLAGS_SENSOR_FAULT) return fmt_error(out, 'R', ERR_FAULT);
      n = fmt_float(out, t->roll, 2);
      out[n++] = ' ';
      n += fmt_float(out + n, t->pitch, 2);
      out[n++] = ' ';
      n += fmt_float(out + n, t->yaw, 2);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    case CMD_F:
      n = fmt_str(out, "F ");
      n += fmt_time(out + n, t->t_sec, t->t_usec);
      out[n++] = ' ';
      n += fmt_float(out + n, t->roll, 6);
      out[n++] = ' ';
      n += fmt_float(out + n, t->pitch, 6);
      out[n++] = ' ';
      n += fmt_float(out + n, t->yaw, 6);
      out[n++] = ' ';
      n += fmt_u32(out + n, t->flags);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    case CMD_I:
      n = fmt_str(out, "I basecomp " BASECOMP_VERSION " proto=" STR(BASECOMP_PROTO)
                  " loop_hz=" STR(LOOP_HZ) " baud=" STR(SERIAL_BAUD) " mag=");
      n += fmt_str(out + n, mag_name(t->mag_chip));
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    case CMD_Q: {
      const uint32_t v[11] = {t->flags, (uint32_t)(t->latched | t->flags), t->loops, t->overruns,
                              t->dt_us, t->dropped, s->clamps, t->rx_lost, t->i2c_timeouts,
                              t->i2c_nacks, t->bus_clears};
      out[n++] = 'Q';
      for (uint8_t i = 0; i < 11; i++) {
        out[n++] = ' ';
        n += fmt_u32(out + n, v[i]);
      }
      t->latched = 0;
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    }
    case CMD_U: {
      uint8_t mask = 0;
      int8_t j[3];
      for (uint8_t i = 0; i < 3; i++) {
        uint8_t clamped;
        j[i] = joint_clamp(c->num[i].ip, &clamped);
        if (clamped) {
          mask |= (uint8_t)(1u << i);
          s->clamps++;
        }
      }
      for (uint8_t i = 0; i < 3; i++) s->joint[i] = j[i];
      s->joints_changed = 1;
      if (s->ob.active) {  // back to the thesis's host mode (and remember it across resets)
        s->ob.active = 0;
        s->ob.pflags &= (uint8_t)~(PF_UNREACHABLE | PF_HOLD);
        s->store_pending = 1;
      }
      if (!s->verbose) return 0;
      out[n++] = 'U';
      for (uint8_t i = 0; i < 3; i++) {
        out[n++] = ' ';
        n += fmt_i32(out + n, j[i]);
      }
      out[n++] = ' ';
      out[n++] = (char)('0' + mask);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    }
    case CMD_S:
      s->stream_hz = (uint8_t)c->num[0].ip;
      n = fmt_str(out, "S ");
      n += fmt_u32(out + n, s->stream_hz);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    case CMD_V:
      s->verbose = (uint8_t)c->num[0].ip;
      n = fmt_str(out, "V ");
      out[n++] = (char)('0' + s->verbose);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    case CMD_O:
    case CMD_H: {  // (v3) H: the heading source, kept in the calibration (K8 stores it)
      const uint8_t v = (uint8_t)c->num[0].ip;
      if (c->type == CMD_O) s->estimator = v;
      else s->cal.heading_src = (float)v;
      out[n++] = c->letter;
      out[n++] = ' ';
      out[n++] = (char)('0' + v);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    }
    case CMD_HDT:
      s->hdt_cdeg = (uint16_t)c->num[0].centi;
      s->hdt_new = 1;
      return 0;
    case CMD_T: {
      float now[3];  // continuity: from the last onboard solve, or from the host's joints
      for (uint8_t i = 0; i < 3; i++)
        now[i] = s->ob.active ? s->ob.theta[i] : (float)s->joint[i] / RAD_TO_DEG_F;
      pointing_set_target(&s->ob, (int16_t)c->num[0].centi, (int16_t)c->num[1].centi, now);
      s->store_pending = 1;
      n = fmt_str(out, "T ");
      n += fmt_cdeg(out + n, s->ob.yaw_cdeg);
      out[n++] = ' ';
      n += fmt_cdeg(out + n, s->ob.elev_cdeg);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    }
    case CMD_P: {
      n = fmt_str(out, "P ");
      out[n++] = (char)('0' + s->ob.active);
      out[n++] = ' ';
      n += fmt_cdeg(out + n, s->ob.yaw_cdeg);
      out[n++] = ' ';
      n += fmt_cdeg(out + n, s->ob.elev_cdeg);
      out[n++] = ' ';
      n += fmt_u32(out + n, s->ob.pflags);
      for (uint8_t i = 0; i < 3; i++) {
        out[n++] = ' ';
        n += fmt_float(out + n, s->ob.theta[i] * RAD_TO_DEG_F, 2);
      }
      out[n++] = ' ';
      n += fmt_u32(out + n, s->ob.solves);
      return (uint8_t)(n + fmt_str(out + n, "\r\n"));
    }
    case CMD_K:
      return exec_k(c, s, out);
    case CMD_ERR:
      return fmt_error(out, c->letter, c->err);
    default:
      return 0;
  }
}
