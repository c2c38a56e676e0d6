// Host driver for the pure firmware modules (compiled with g++ from ../basecomp/*.cpp).
// tests/test_firmware.py feeds it vectors that Python makes with thesis_lib and compares.
//
//   hostcheck kalman <wrap 0|1>   stdin "z rate dt" per line      -> angle
//   hostcheck attitude            stdin 9 raw counts per line     -> 9 conditioned, roll pitch yaw
//   hostcheck attitude_cal        stdin: 25 calibration floats (calib.h order), then 9 raw counts
//                                 per line -> 9 conditioned (attitude_condition_cal), roll pitch yaw
//   hostcheck calrec              stdin "enc <25 floats>" -> 104 hex bytes;
//                                 "dec <104 hex bytes>" -> "status <25 floats>"; "crc <hex bytes>"
//   hostcheck estimator           stdin "t_us ax..mz mag_ok"      -> roll pitch yaw z_roll z_pitch z_yaw dt
//   hostcheck qfilter             stdin "t_us ax..mz mag_ok"      -> roll pitch yaw(NWU) qw qx qy qz
//                                 (the loop's order: thesis estimator, then onboard with its dt)
//   hostcheck lever               stdin "rx ry rz" (m), then "dt ax ay az gx gy gz" per line
//                                 -> compensated ax ay az, alpha x y z (lever_arm.h)
//   hostcheck servo               (no input) v in -1000..1000     -> "v joint clamped position pulse_us"
//   hostcheck fmt <digits>        stdin floats (C99 hex or decimal) -> Arduino-style formatting
//   hostcheck clock               stdin micros() readings         -> unwrapped t_us
//   hostcheck row                 stdin "sec usec ax..mz mag_new" -> stream row bytes
//   hostcheck proto <flags>       stdin "<t_ms> [hex bytes]"      -> reply bytes, then "#STATE ..."
//                                 ("~" among the bytes: received bytes were lost there;
//                                 "#HDT <cdeg>" after each accepted NMEA HDT, "#HEADING 1" at
//                                 the end after H1)
//   hostcheck health <n_words>    stdin n_words ints per line     -> "frozen overflow" per read
//   hostcheck ik                  stdin "yaw_d pitch_d roll pitch yaw has_t0 t0_1 t0_2 t0_3
//                                 lo1 hi1 lo2 hi2 lo3 hi3" (floats, C99 hex or decimal)
//                                                                 -> "theta1 theta2 theta3 flags"
//   hostcheck pulse               stdin joint angles (rad)        -> pulse width (us)
//   hostcheck eeprom              stdin "dec b0 .. b7" (hex bytes) -> "status mode yaw elev"
//                                 or "enc active yaw_cdeg elev_cdeg" -> 8 hex bytes
//   hostcheck onboard             stdin "t yaw_cdeg elev_cdeg" | "s roll pitch yaw ok" per line
//                                 -> per s: "changed us1 us2 us3 pflags theta1 theta2 theta3"
// Floats are printed with %.9g (exact float32 round trip).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "attitude.h"
#include "calib.h"
#include "estimator.h"
#include "health.h"
#include "ik_closed.h"
#include "kalman.h"
#include "lever_arm.h"
#include "qfilter_step.h"
#include "pointing.h"
#include "magnetometer.h"
#include "protocol.h"
#include "servo_map.h"

static int usage() {
  std::fprintf(stderr, "usage: hostcheck kalman|attitude|estimator|qfilter|servo|fmt|clock|row|proto|health|ik|pulse|eeprom|onboard ...\n");
  return 2;
}

static int run_kalman(int wrap) {
  Kalman k;
  kalman_init(&k, wrap != 0);
  float z, rate, dt;
  char line[256];
  while (std::fgets(line, sizeof line, stdin)) {
    if (std::sscanf(line, "%f %f %f", &z, &rate, &dt) != 3) return 3;
    std::printf("%.9g\n", (double)kalman_step(&k, z, rate, dt));
  }
  return 0;
}

static int run_attitude() {
  char line[256];
  int v[9];
  while (std::fgets(line, sizeof line, stdin)) {
    if (std::sscanf(line, "%d %d %d %d %d %d %d %d %d", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                    &v[6], &v[7], &v[8]) != 9)
      return 3;
    int16_t raw[9];
    for (int i = 0; i < 9; i++) raw[i] = (int16_t)v[i];
    float c[9], roll, pitch;
    attitude_condition(raw, c);
    attitude_tilt(c, &roll, &pitch);
    const float yaw = attitude_yaw(c, roll, pitch);
    for (int i = 0; i < 9; i++) std::printf("%.9g ", (double)c[i]);
    std::printf("%.9g %.9g %.9g\n", (double)roll, (double)pitch, (double)yaw);
  }
  return 0;
}

static int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

static bool read_cal(const char* line, Calibration* cal) {
  float* f = cal->acc_off;  // the struct is 25 packed floats in record order (calib.cpp)
  const char* p = line;
  for (int i = 0; i < CAL_N_FLOATS; i++) {
    char* end = nullptr;
    f[i] = std::strtof(p, &end);
    if (end == p) return false;
    p = end;
  }
  return true;
}

static int run_attitude_cal() {
  char line[2048];
  Calibration cal;
  if (!std::fgets(line, sizeof line, stdin) || !read_cal(line, &cal)) return 3;
  int v[9];
  while (std::fgets(line, sizeof line, stdin)) {
    if (std::sscanf(line, "%d %d %d %d %d %d %d %d %d", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                    &v[6], &v[7], &v[8]) != 9)
      return 3;
    int16_t raw[9];
    for (int i = 0; i < 9; i++) raw[i] = (int16_t)v[i];
    float c[9], roll, pitch;
    attitude_condition_cal(raw, &cal, c);
    attitude_tilt(c, &roll, &pitch);
    const float yaw = attitude_yaw(c, roll, pitch);
    for (int i = 0; i < 9; i++) std::printf("%.9g ", (double)c[i]);
    std::printf("%.9g %.9g %.9g\n", (double)roll, (double)pitch, (double)yaw);
  }
  return 0;
}

static int run_calrec() {
  char line[2048];
  while (std::fgets(line, sizeof line, stdin)) {
    uint8_t rec[CAL_RECORD_LEN];
    if (!std::strncmp(line, "enc ", 4)) {
      Calibration cal;
      if (!read_cal(line + 4, &cal)) return 3;
      calib_encode(&cal, rec);
      for (int i = 0; i < CAL_RECORD_LEN; i++) std::printf("%02x", rec[i]);
      std::printf("\n");
    } else if (!std::strncmp(line, "dec ", 4) || !std::strncmp(line, "crc ", 4)) {
      int n = 0;
      uint8_t buf[256];
      for (const char* q = line + 4; q[0] && q[1] && n < 256; q += 2) {
        const int hi = hexval(q[0]), lo = hexval(q[1]);
        if (hi < 0 || lo < 0) break;
        buf[n++] = (uint8_t)(hi * 16 + lo);
      }
      if (line[0] == 'c') {
        std::printf("%04x\n", crc16_ccitt_false(buf, (uint8_t)n));
        continue;
      }
      if (n != CAL_RECORD_LEN) return 3;
      Calibration cal;
      calib_thesis(&cal);
      const uint8_t st = calib_decode(buf, &cal);
      std::printf("%u", st);
      const float* f = cal.acc_off;
      for (int i = 0; i < CAL_N_FLOATS; i++) std::printf(" %.9g", (double)f[i]);
      std::printf("\n");
    } else {
      return 3;
    }
  }
  return 0;
}

// One stdin row of the estimator modes: "t_ms ax ay az gx gy gz mx my mz mag_ok".
// Returns 1 on a row, 0 at the end of input, -1 on a malformed row.
static int read_sensor_row(int16_t raw[9], uint32_t* t_ms, uint8_t* mag_ok) {
  char line[256];
  if (!std::fgets(line, sizeof line, stdin)) return 0;
  unsigned long t;
  int v[9], m;
  if (std::sscanf(line, "%lu %d %d %d %d %d %d %d %d %d %d", &t, &v[0], &v[1], &v[2], &v[3],
                  &v[4], &v[5], &v[6], &v[7], &v[8], &m) != 11)
    return -1;
  for (int i = 0; i < 9; i++) raw[i] = (int16_t)v[i];
  *t_ms = (uint32_t)t;
  *mag_ok = (uint8_t)m;
  return 1;
}

static Calibration g_thesis_cal;  // the firmware's default calibration (Eq 5.1 bit for bit)

static void estimator_start(Estimator* e) {
  estimator_init(e);
  calib_thesis(&g_thesis_cal);
  e->cal = &g_thesis_cal;
}

static int run_estimator() {
  Estimator e;
  estimator_start(&e);
  int16_t raw[9];
  uint32_t t;
  uint8_t mag_ok;
  int got;
  while ((got = read_sensor_row(raw, &t, &mag_ok)) == 1) {
    estimator_update(&e, raw, t, mag_ok);
    std::printf("%.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", (double)e.roll, (double)e.pitch,
                (double)e.yaw, (double)e.z_roll, (double)e.z_pitch, (double)e.z_yaw, (double)e.dt);
  }
  return got < 0 ? 3 : 0;
}

static int run_lever() {
  char line[512];
  float r[3];
  if (!std::fgets(line, sizeof line, stdin) ||
      std::sscanf(line, "%f %f %f", &r[0], &r[1], &r[2]) != 3)
    return 3;
  LeverArm l;
  lever_init(&l);
  float dt, a[3], w[3];
  while (std::fgets(line, sizeof line, stdin)) {
    if (std::sscanf(line, "%f %f %f %f %f %f %f", &dt, &a[0], &a[1], &a[2], &w[0], &w[1],
                    &w[2]) != 7)
      return 3;
    float al[3] = {0.0f, 0.0f, 0.0f};
    lever_compensate(&l, r, w, dt, a, al);
    std::printf("%.9g %.9g %.9g %.9g %.9g %.9g\n", (double)a[0], (double)a[1], (double)a[2],
                (double)al[0], (double)al[1], (double)al[2]);
  }
  return 0;
}

static int run_qfilter() {
  Estimator e;
  estimator_start(&e);
  QFilter f;
  qf_init(&f);
  int16_t raw[9];
  uint32_t t;
  uint8_t mag_ok;
  int got;
  while ((got = read_sensor_row(raw, &t, &mag_ok)) == 1) {
    float c[9];
    estimator_update_c(&e, raw, t, mag_ok, c);
    qfilter_step(&f, c, e.dt, mag_ok);
    float r, p, y;
    qfilter_angles(&f, &r, &p, &y);
    std::printf("%.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", (double)r, (double)p, (double)y,
                (double)f.q[0], (double)f.q[1], (double)f.q[2], (double)f.q[3]);
  }
  return got < 0 ? 3 : 0;
}

static int run_servo() {
  for (int v = -1000; v <= 1000; v++) {
    uint8_t clamped;
    const int8_t j = joint_clamp(v, &clamped);
    std::printf("%d %d %d %d %u\n", v, j, clamped, servo_position(j), servo_pulse_us(j));
  }
  return 0;
}

static int run_fmt(int digits) {
  char line[256], out[REPLY_MAX];
  while (std::fgets(line, sizeof line, stdin)) {
    const float x = std::strtof(line, nullptr);
    fmt_float(out, x, (uint8_t)digits);
    std::printf("%s\n", out);
  }
  return 0;
}

static int run_clock() {
  Clock64 c;
  clock_init(&c);
  char line[256], out[32];
  while (std::fgets(line, sizeof line, stdin)) {
    clock_update(&c, (uint32_t)std::strtoul(line, nullptr, 10));
    fmt_time(out, c.sec, c.usec);
    std::printf("%s\n", out);
  }
  return 0;
}

static int run_row() {
  char line[256], out[REPLY_MAX];
  unsigned long sec, usec;
  int v[9], fresh;
  while (std::fgets(line, sizeof line, stdin)) {
    if (std::sscanf(line, "%lu %lu %d %d %d %d %d %d %d %d %d %d", &sec, &usec, &v[0], &v[1],
                    &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &fresh) != 12)
      return 3;
    int16_t raw[9];
    for (int i = 0; i < 9; i++) raw[i] = (int16_t)v[i];
    const uint8_t n = fmt_row(out, (uint32_t)sec, (uint32_t)usec, raw, (uint8_t)fresh);
    std::fwrite(out, 1, n, stdout);
  }
  return 0;
}


static int run_proto(int flags) {
  Parser p;
  ProtoState s;
  proto_state_init(&s);
  Telemetry t;
  std::memset(&t, 0, sizeof t);
  t.t_sec = 12;
  t.t_usec = 345678;
  t.roll = 0.25f;
  t.pitch = -1.5f;
  t.yaw = 3.0f;
  t.flags = (uint16_t)flags;
  t.loops = 42;
  t.overruns = 1;
  t.dt_us = 20000;
  t.dropped = 3;
  t.mag_chip = MAG_HMC5883L;
  t.rx_lost = 4;
  t.i2c_timeouts = 5;
  t.i2c_nacks = 6;
  t.bus_clears = 7;
  char reply[REPLY_MAX];
  Command c;
  char line[4096];
  auto handle = [&](const Command& cmd) {
    const uint8_t n = proto_execute(&cmd, &s, &t, reply);
    std::fwrite(reply, 1, n, stdout);
    if (s.hdt_new) {  // (v3) an accepted NMEA HDT sentence: its heading in hundredths
      std::printf("#HDT %u\n", s.hdt_cdeg);
      s.hdt_new = 0;
    }
  };
  while (std::fgets(line, sizeof line, stdin)) {
    char* rest = nullptr;
    const unsigned long ms = std::strtoul(line, &rest, 10);
    if (p.poll((uint32_t)ms, &c)) handle(c);
    for (char* q = rest; *q && *q != '\n'; q++) {
      if (*q == ' ') continue;
      if (*q == '~') {  // the next byte follows lost ones (uart0.h gap())
        if (p.lost((uint32_t)ms, &c)) handle(c);
        continue;
      }
      const int hi = hexval(q[0]), lo = q[1] ? hexval(q[1]) : -1;
      if (hi < 0 || lo < 0) return 3;
      q++;
      if (p.poll((uint32_t)ms, &c)) handle(c);
      if (p.feed((uint8_t)(hi * 16 + lo), (uint32_t)ms, &c)) handle(c);
    }
  }
  std::printf("#STATE %u %u %d %d %d %lu\n", s.verbose, s.stream_hz, s.joint[0], s.joint[1],
              s.joint[2], (unsigned long)s.clamps);
  if (s.ob.active || s.ob.yaw_cdeg || s.ob.elev_cdeg)  // protocol 2: the onboard target
    std::printf("#ONBOARD %u %d %d\n", s.ob.active, s.ob.yaw_cdeg, s.ob.elev_cdeg);
  if (s.cal.heading_src != 0.0f)  // (v3) H1: the gyrocompass heading
    std::printf("#HEADING %g\n", (double)s.cal.heading_src);
  return 0;
}

static int run_health(int n_words) {
  FrozenDetector d;
  frozen_init(&d, (uint8_t)n_words);
  char line[256];
  while (std::fgets(line, sizeof line, stdin)) {
    int16_t w[6] = {0, 0, 0, 0, 0, 0};
    char* p = line;
    for (int i = 0; i < n_words && i < 6; i++) w[i] = (int16_t)std::strtol(p, &p, 10);
    const unsigned fz = frozen_update(&d, w);
    std::printf("%u %u\n", fz, (unsigned)hmc_overflow(w));
  }
  return 0;
}

static int run_ik() {
  char line[1024];
  while (std::fgets(line, sizeof line, stdin)) {
    float v[15];
    char* p = line;
    for (int i = 0; i < 15; i++) {
      char* end = nullptr;
      v[i] = std::strtof(p, &end);
      if (end == p) return 3;
      p = end;
    }
    IkTarget t;
    ik_target(&t, v[0], v[1]);
    IkLimits lim;
    for (int i = 0; i < 3; i++) {
      lim.lo[i] = v[9 + 2 * i];
      lim.hi[i] = v[10 + 2 * i];
    }
    float th[3];
    const uint8_t f = ik_solve(&t, v[2], v[3], v[4], v[5] != 0.0f ? v + 6 : nullptr, &lim, th);
    std::printf("%.9g %.9g %.9g %u\n", (double)th[0], (double)th[1], (double)th[2], f);
  }
  return 0;
}

static int run_pulse() {
  char line[256];
  while (std::fgets(line, sizeof line, stdin))
    std::printf("%u\n", servo_pulse_from_rad(std::strtof(line, nullptr)));
  return 0;
}

static int run_eeprom() {
  char line[256];
  while (std::fgets(line, sizeof line, stdin)) {
    if (!std::strncmp(line, "dec", 3)) {
      uint8_t rec[EE_RECORD_LEN];
      char* p = line + 3;
      for (int i = 0; i < EE_RECORD_LEN; i++) rec[i] = (uint8_t)std::strtoul(p, &p, 16);
      uint8_t mode = 0;
      int16_t y = 0, e = 0;
      const uint8_t v = pointing_decode(rec, &mode, &y, &e);
      std::printf("%u %u %d %d\n", v, mode, y, e);
    } else if (!std::strncmp(line, "enc", 3)) {
      int a, y, e;
      if (std::sscanf(line + 3, "%d %d %d", &a, &y, &e) != 3) return 3;
      Pointing ob;
      pointing_init(&ob);
      ob.active = (uint8_t)a;
      ob.yaw_cdeg = (int16_t)y;
      ob.elev_cdeg = (int16_t)e;
      uint8_t rec[EE_RECORD_LEN];
      pointing_encode(&ob, rec);
      for (int i = 0; i < EE_RECORD_LEN; i++) std::printf("%02x%c", rec[i], i + 1 < EE_RECORD_LEN ? ' ' : '\n');
    } else {
      return 3;
    }
  }
  return 0;
}

// (issue 19) servo_lead: lines "x0 x1 x2" (desired pulses, us) -> "c0 c1 c2 p0 p1 p2" (the
// pulses sent and the servo positions servo_lead predicts), from an unknown position
static int run_lead() {
  uint16_t pos[3] = {0, 0, 0};
  char line[256];
  while (std::fgets(line, sizeof line, stdin)) {
    unsigned a, b, c;
    if (std::sscanf(line, "%u %u %u", &a, &b, &c) != 3) return 3;
    uint16_t us[3] = {(uint16_t)a, (uint16_t)b, (uint16_t)c};
    servo_lead(pos, us);
    std::printf("%u %u %u %u %u %u\n", us[0], us[1], us[2], pos[0], pos[1], pos[2]);
  }
  return 0;
}

static int run_onboard() {
  Pointing ob;
  pointing_init(&ob);
  char line[256];
  while (std::fgets(line, sizeof line, stdin)) {
    if (line[0] == 't') {
      int y, e;
      if (std::sscanf(line + 1, "%d %d", &y, &e) != 2) return 3;
      const float zero[3] = {0, 0, 0};
      pointing_set_target(&ob, (int16_t)y, (int16_t)e, zero);
    } else if (line[0] == 's') {
      float r, p, y;
      int ok;
      if (std::sscanf(line + 1, "%f %f %f %d", &r, &p, &y, &ok) != 4) return 3;
      uint16_t us[3] = {0, 0, 0};
      const uint8_t ch = pointing_step(&ob, r, p, y, (uint8_t)ok, us);
      std::printf("%u %u %u %u %u %.9g %.9g %.9g\n", ch, us[0], us[1], us[2], ob.pflags,
                  (double)ob.theta[0], (double)ob.theta[1], (double)ob.theta[2]);
    } else {
      return 3;
    }
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const char* m = argv[1];
  const int arg = argc > 2 ? std::atoi(argv[2]) : 0;
  if (!std::strcmp(m, "kalman")) return run_kalman(arg);
  if (!std::strcmp(m, "attitude")) return run_attitude();
  if (!std::strcmp(m, "attitude_cal")) return run_attitude_cal();
  if (!std::strcmp(m, "calrec")) return run_calrec();
  if (!std::strcmp(m, "estimator")) return run_estimator();
  if (!std::strcmp(m, "qfilter")) return run_qfilter();
  if (!std::strcmp(m, "lever")) return run_lever();
  if (!std::strcmp(m, "lead")) return run_lead();
  if (!std::strcmp(m, "servo")) return run_servo();
  if (!std::strcmp(m, "fmt")) return run_fmt(arg);
  if (!std::strcmp(m, "clock")) return run_clock();
  if (!std::strcmp(m, "row")) return run_row();
  if (!std::strcmp(m, "proto")) return run_proto(arg);
  if (!std::strcmp(m, "health")) return run_health(arg);
  if (!std::strcmp(m, "ik")) return run_ik();
  if (!std::strcmp(m, "pulse")) return run_pulse();
  if (!std::strcmp(m, "eeprom")) return run_eeprom();
  if (!std::strcmp(m, "onboard")) return run_onboard();
  return usage();
}
