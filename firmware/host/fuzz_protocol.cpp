// libFuzzer target for the serial protocol (parser + executor + servo mapping), built with
// clang++ -fsanitize=fuzzer,address,undefined by `make -C firmware host`.
//
// Input: a byte stream; byte 0xFF followed by one byte d advances the clock by d * 8 ms
// (so timeouts are exercised), every other byte is received on the serial line. Invariants
// checked on every step (abort = a finding):
//   - every joint angle the executor applies is in [-90, 90] and its pulse in [544, 2400] us;
//   - a valid U applies exactly the truncated, clamped values of its three numbers;
//   - a reply fits its buffer, is a whole line ("\r\n" at the end, no other CR/LF) and is
//     printable ASCII;
//   - the parser never holds more than LINE_MAX bytes; state changes only through
//     complete commands (errors change nothing).
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "config.h"
#include "protocol.h"
#include "servo_map.h"

#define CHECK(cond)             \
  do {                          \
    if (!(cond)) __builtin_trap(); \
  } while (0)

static void check_reply(const char* r, uint8_t n) {
  CHECK(n < REPLY_MAX);
  CHECK(r[n] == 0);
  if (n == 0) return;
  CHECK(n >= 3 && r[n - 2] == '\r' && r[n - 1] == '\n');
  for (uint8_t i = 0; i + 2 < n; i++) CHECK(r[i] >= 32 && r[i] < 127);
}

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
  t.flags = size ? (data[0] & 0x80) : 0;  // sometimes a sensor fault
  char reply[REPLY_MAX + 8];
  uint32_t now = 0;
  Command c;
  for (size_t i = 0; i < size; i++) {
    if (data[i] == 0xFF && i + 1 < size) {
      now += (uint32_t)data[++i] * 8u;
      if (p.poll(now, &c)) {
        CHECK(c.type == CMD_ERR && c.err == ERR_TIMEOUT);
        const ProtoState before = s;
        check_reply(reply, proto_execute(&c, &s, &t, reply));
        CHECK(std::memcmp(&before, &s, sizeof s) == 0);
      }
      continue;
    }
    if (!p.feed(data[i], now, &c)) {
      CHECK(p.length() < LINE_MAX);
      continue;
    }
    const ProtoState before = s;
    std::memset(reply, 0x55, sizeof reply);
    const uint8_t n = proto_execute(&c, &s, &t, reply);
    check_reply(reply, n);
    CHECK(reply[REPLY_MAX] == 0x55);  // nothing written past the buffer
    if (c.type == CMD_U) {
      CHECK(c.n == 3);
      for (int k = 0; k < 3; k++) {
        const int32_t v = c.num[k].ip;
        const int32_t want = v < -90 ? -90 : v > 90 ? 90 : v;
        CHECK(s.joint[k] == want);
        CHECK(s.joint[k] >= JOINT_MIN && s.joint[k] <= JOINT_MAX);
        const uint16_t us = servo_pulse_us(s.joint[k]);
        CHECK(us >= SERVO_MIN_US && us <= SERVO_MAX_US);
      }
      CHECK(s.joints_changed == 1);
      s.joints_changed = 0;
    } else if (c.type == CMD_S) {
      CHECK(s.stream_hz == 0 || s.stream_hz == 1 || s.stream_hz == 2 || s.stream_hz == 5 ||
            s.stream_hz == 10);
    } else if (c.type == CMD_V) {
      CHECK(s.verbose <= 1);
    } else {
      // errors and read-only commands change nothing
      CHECK(std::memcmp(before.joint, s.joint, sizeof s.joint) == 0);
      CHECK(before.verbose == s.verbose && before.stream_hz == s.stream_hz);
      CHECK(before.clamps == s.clamps);
    }
    for (int k = 0; k < 3; k++) CHECK(s.joint[k] >= JOINT_MIN && s.joint[k] <= JOINT_MAX);
  }
  return 0;
}
