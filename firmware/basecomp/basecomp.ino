#include "size_opt.h"  // first: the size options (size_opt.h)
// basecomp: base-attitude estimation and servo driving for the RRR pointing arm of
// Maciel (UFJF, 2016), rebuilt from the thesis's Appendix C sketch.
//
// GY-87 (MPU6050 + HMC5883L) -> Eq 5.1 conditioning -> roll/pitch (Eq 3.6-3.7) and
// tilt-compensated yaw (Eq 3.11) -> three 2-state Kalman filters (Appendix C) -> serial;
// joint angles from the host -> clamp [-90, 90] -> three servos (pins 9, 10, 11); or, in the
// onboard mode of protocol 2 (T), the closed-form IK on the UNO itself -> servos.
// What differs from the thesis sketch, and the serial protocol: ../PROTOCOL.md.
// Build: `make -C firmware` (or open this folder in the Arduino IDE / arduino-cli).
#include <Arduino.h>
#include <avr/eeprom.h>

#include "attitude.h"
#include "calib.h"
#include "config.h"
#include "estimator.h"
#include "health.h"
#include "magnetometer.h"
#include "i2c_regs.h"
#include "kalman.h"
#include "mpu6050.h"
#include "nmea_hdt.h"
#include "qfilter_step.h"
#include "pointing.h"
#include "protocol.h"
#include "servo_map.h"
#include "phase.h"
#include "servo_timer1.h"
#include "uart0.h"

// The own UART driver (uart0.h) under the core's name: it counts the received bytes it had to
// drop and marks where, so that a line that lost a byte is discarded (PROTOCOL.md "Framing").
#define Serial g_uart0

// make -C firmware builds with a 128-byte transmit buffer (Makefile DEFS); an IDE build has the
// core's 64 B: add -DSERIAL_TX_BUFFER_SIZE=128 to the build flags, e.g.
// arduino-cli compile --build-property "build.extra_flags=-DSERIAL_TX_BUFFER_SIZE=128".
#if SERIAL_TX_BUFFER_SIZE < 128
#warning "basecomp: SERIAL_TX_BUFFER_SIZE < 128: stream rows longer than the buffer block the loop"
#endif

static Parser g_parser;
static ProtoState g_proto;
static Telemetry g_tel;
static char g_reply[REPLY_MAX];

static Estimator g_est;
static QFilter g_qf;  // the onboard estimator: runs while O1 is selected, restarted by O1
static uint8_t g_qf_running;
static Clock64 g_clock;
static FrozenDetector g_fz_mpu, g_fz_hmc;
static int16_t g_raw[N_CHANNELS];
static int16_t g_row_mag[3];  // magnetometer words of the previous stream row
static int16_t g_good_mag[3]; // last successfully read magnetometer words

static uint8_t g_mpu_id_flag, g_hmc_id_flag;    // FLAG_*_ID from the last initialisation
static uint8_t g_mpu_needs_init, g_hmc_needs_init;
static uint32_t g_mpu_try_ms, g_hmc_try_ms;
static uint8_t g_overrun;                        // FLAG_OVERRUN of the last iteration
static uint8_t g_stream_count;
static uint8_t g_row_mag_valid;   // a row has been sent (g_row_mag holds its words)
static uint8_t g_mag_read_since_row;  // a good magnetometer read since the previous row
static uint32_t g_next_tick_us;
static uint32_t g_rx_ms;  // loop time of the last received byte
static uint32_t g_grid_us;  // a recent start of a servo frame minus FRAME_LEAD_US (micros())
static uint8_t g_bus_onboard = 0xFF;     // mode the I2C clock is set for (0xFF: not yet)
static uint8_t g_ee_img[EE_RECORD_LEN];  // record being written to EEPROM, one byte per loop
static uint8_t g_ee_next = EE_RECORD_LEN;  // next byte of g_ee_img to write (LEN: idle)
static uint8_t g_cal_img[CAL_RECORD_LEN];     // calibration record being written (K8)
static uint8_t g_cal_next = CAL_RECORD_LEN;   // next byte of g_cal_img to write (LEN: idle)
// (v3) loop iterations since the last valid HDT sentence, saturating at 254; 255: none yet
static uint8_t g_hdt_age = 255;
// (issue 19) onboard pointing: the servos' positions as servo_lead predicts them (us; 0 unknown)
static uint16_t g_servo_pos[3];

static void send_reply(const Command* cmd) {
  const uint8_t n = proto_execute(cmd, &g_proto, &g_tel, g_reply);
  if (n) Serial.write((const uint8_t*)g_reply, n);
  if (g_proto.joints_changed) {
    uint16_t us[3];
    for (uint8_t i = 0; i < 3; i++) us[i] = servo_pulse_us(g_proto.joint[i]);
    servo_set(us);
    g_proto.joints_changed = 0;
  }
  if (g_proto.store_pending) {  // T, or a U that ended onboard mode: (re)start the record
    pointing_encode(&g_proto.ob, g_ee_img);
    g_ee_next = 0;
    g_proto.store_pending = 0;
  }
  if (g_proto.cal_store_pending) {  // K8: a snapshot of the calibration in use, CRC last
    calib_encode(&g_proto.cal, g_cal_img);
    g_cal_next = 0;
    g_proto.cal_store_pending = 0;
  }
}

// Write the next byte of a pending EEPROM record when the EEPROM is free (a byte takes 3.4 ms
// in hardware, so one per 20 ms iteration never waits); the CRC byte goes last, so a reset
// mid-way leaves a record that fails its check (ignored and flagged at the next boot).
static void eeprom_service(void) {
  if (g_ee_next < EE_RECORD_LEN && eeprom_is_ready()) {
    eeprom_update_byte((uint8_t*)(EE_RECORD_ADDR + g_ee_next), g_ee_img[g_ee_next]);
    if (++g_ee_next == EE_RECORD_LEN) g_proto.ob.pflags &= (uint8_t)~PF_EEPROM_BAD;
  } else if (g_cal_next < CAL_RECORD_LEN && eeprom_is_ready()) {  // the calibration record
    eeprom_update_byte((uint8_t*)(CAL_RECORD_ADDR + g_cal_next), g_cal_img[g_cal_next]);
    g_cal_next++;
  }
  if (g_ee_next < EE_RECORD_LEN) g_proto.ob.pflags |= PF_EEPROM_BUSY;
  else g_proto.ob.pflags &= (uint8_t)~PF_EEPROM_BUSY;
}

// The I2C clock of the mode: I2C_HZ in host mode, ONBOARD_I2C_HZ in onboard mode (between
// transactions: the TWI is idle outside the sensor phase).
static void bus_speed_update(void) {
  if (g_bus_onboard == g_proto.ob.active) return;
  g_bus_onboard = g_proto.ob.active;
  i2c_set_clock(g_bus_onboard ? ONBOARD_I2C_HZ : I2C_HZ);
}

// Boot: restore the onboard target kept in EEPROM (PROTOCOL.md "Onboard target in EEPROM").
// noinline: its 104-byte record buffer is then freed after boot (inlined into main, it stayed
// on the stack for ever: the stack high-water mark, tests/test_budget.py)
__attribute__((noinline)) static void eeprom_restore(void) {
  {  // the calibration record (protocol 3): empty or corrupt -> the thesis's values, CAL_DEFAULT
    uint8_t crec[CAL_RECORD_LEN];
    eeprom_read_block(crec, (const void*)CAL_RECORD_ADDR, CAL_RECORD_LEN);
    if (calib_decode(crec, &g_proto.cal) == 1) g_proto.cal_default = 0;
  }
  uint8_t rec[EE_RECORD_LEN], mode = 0;
  int16_t y = 0, e = 0;
  eeprom_read_block(rec, (const void*)EE_RECORD_ADDR, EE_RECORD_LEN);
  const uint8_t v = pointing_decode(rec, &mode, &y, &e);
  if (v == 2) {
    g_proto.ob.pflags |= PF_EEPROM_BAD;  // corrupt: ignored, host mode
  } else if (v == 1 && mode == 1) {
    const float zero[3] = {0.0f, 0.0f, 0.0f};  // the servos start at 0 deg
    pointing_set_target(&g_proto.ob, y, e, zero);
    g_proto.ob.pflags |= PF_RESTORED;
  }
}

static void init_mpu(uint32_t now_ms) {
  g_mpu_try_ms = now_ms;
  const uint8_t f = mpu6050_init();
  g_mpu_id_flag = f & FLAG_MPU_ID;
  g_mpu_needs_init = f != 0;
}

static void init_hmc(uint32_t now_ms) {
  g_hmc_try_ms = now_ms;
  const uint8_t f = mag_init(&g_tel.mag_chip);  // the HMC5883L, or a clone's QMC5883L
  g_hmc_id_flag = f & FLAG_HMC_ID;
  g_hmc_needs_init = f != 0;
}

// The first point of the loop's 20 ms grid (FRAME_LEAD_US before a servo frame) at or after now.
// g_grid_us is at most ~1 s behind now: a few additions, no 32-bit division.
static uint32_t next_grid_tick(uint32_t now) {
  uint32_t t = g_grid_us;
  while ((int32_t)(now - t) > 0) t += LOOP_PERIOD_US;
  return t;
}

void setup() {
  PHASE(PHASE_SETUP);
  servo_begin(servo_pulse_us(0));  // the thesis attaches the servos first
  g_grid_us = micros() + FRAME_FIRST_US - FRAME_LEAD_US;
  Serial.begin(SERIAL_BAUD);

  proto_state_init(&g_proto);
  eeprom_restore();

  // Thesis handshake: print 'a', wait for 'a' (everything else is read and dropped). A board
  // with a restored onboard target stops waiting after HANDSHAKE_ONBOARD_MS (no host needed).
  Serial.println('a');
  clock_init(&g_clock);
  const uint32_t wait_start = millis();
  while (Serial.read() != 'a') {
    clock_update(&g_clock, micros());  // t_us counts from boot even after a wait > 71 min
    // keep the grid point recent (1 s is 50 frames)
    if ((uint32_t)(micros() - g_grid_us) >= 1000000UL) g_grid_us += 1000000UL;
    if (g_proto.ob.active && millis() - wait_start >= HANDSHAKE_ONBOARD_MS) break;
  }

  i2c_begin(I2C_HZ);  // as Wire.begin(): 100 kHz until the mode is known
  bus_speed_update();
  Serial.println(F("Initializing I2C devices..."));
  const uint32_t now_ms = millis();
  frozen_init(&g_fz_mpu, 6);
  frozen_init(&g_fz_hmc, 3);
  init_mpu(now_ms);  // also enables the bypass that exposes the HMC5883L
  Serial.println(g_mpu_needs_init ? F("MPU6050 connection failed")
                                  : F("MPU6050 connection successful"));
  init_hmc(now_ms);
  if (g_tel.mag_chip == MAG_QMC5883L)  // a clone: name its chip (PROTOCOL.md "Boot")
    Serial.println(g_hmc_needs_init ? F("QMC5883L connection failed")
                                    : F("QMC5883L connection successful"));
  else
    Serial.println(g_hmc_needs_init ? F("HMC5883l connection failed")
                                    : F("HMC5883l connection successful"));

  estimator_init(&g_est);
  g_est.cal = &g_proto.cal;  // the conditioning uses the board's calibration (K, EEPROM)
  qf_init(&g_qf);
  g_parser.reset();
  // the first iteration starts on the grid: wait for it here (still the setup phase)
  g_next_tick_us = next_grid_tick(micros());
  while ((int32_t)(micros() - g_next_tick_us) < 0) {
  }
  PHASE(PHASE_IDLE);
}

// Phase 1: read both sensors and work out the fault flags.
static uint16_t read_sensors(uint32_t now_ms) {
  uint16_t flags = 0;
  if (!mpu6050_read(g_raw)) {
    flags |= FLAG_MPU_NACK;
    g_mpu_needs_init = 1;
  } else if (frozen_update(&g_fz_mpu, g_raw)) {
    flags |= FLAG_MPU_FROZEN;  // e.g. a chip reset to sleep by a brown-out: re-initialise
    g_mpu_needs_init = 1;
  } else if (mpu_saturated(g_raw)) {
    flags |= FLAG_SATURATED;  // a word at full scale or no gravity: not a trustworthy reading
  }
  if (!mag_read(g_tel.mag_chip, g_raw + MX)) {
    flags |= FLAG_HMC_NACK;
    g_hmc_needs_init = 1;
    for (uint8_t i = 0; i < 3; i++) g_raw[MX + i] = g_good_mag[i];  // repeat the last good one
  } else {
    for (uint8_t i = 0; i < 3; i++) g_good_mag[i] = g_raw[MX + i];
    g_mag_read_since_row = 1;
    if (frozen_update(&g_fz_hmc, g_raw + MX)) {
      flags |= FLAG_HMC_FROZEN;  // e.g. left in idle/single mode: re-initialise
      g_hmc_needs_init = 1;
    }
    if (hmc_overflow(g_raw + MX)) flags |= FLAG_HMC_OVERFLOW;
  }
  // Re-initialise a sensor that failed, at most once a second (the MPU first: bypass).
  if (g_mpu_needs_init && now_ms - g_mpu_try_ms >= 1000) {
    init_mpu(now_ms);
    if (!g_mpu_needs_init) g_hmc_needs_init = 1;
  }
  if (g_hmc_needs_init && now_ms - g_hmc_try_ms >= 1000) init_hmc(now_ms);
  return (uint16_t)(flags | g_mpu_id_flag | g_hmc_id_flag);
}

// Phase 4 helper: one stream row (PROTOCOL.md "S"), dropped rather than blocking the loop.
static void stream_row(void) {
  // mag_new: a magnetometer sample read since the previous row that differs from that row's
  // (PROTOCOL.md "S"); 0 with 0,0,0 until the first good read
  uint8_t fresh = g_mag_read_since_row && !g_row_mag_valid;
  for (uint8_t i = 0; i < 3; i++) {
    if (g_mag_read_since_row && g_raw[MX + i] != g_row_mag[i]) fresh = 1;
  }
  const uint8_t n = fmt_row(g_reply, g_clock.sec, g_clock.usec, g_raw, fresh);
  const int room = Serial.availableForWrite();
  // a row longer than the whole buffer (only with a 64 B buffer) goes out when it is empty
  if (room >= n || room == SERIAL_TX_BUFFER_SIZE - 1) {
    Serial.write((const uint8_t*)g_reply, n);
    for (uint8_t i = 0; i < 3; i++) g_row_mag[i] = g_raw[MX + i];
    g_row_mag_valid = 1;
    g_mag_read_since_row = 0;
  } else {
    g_tel.dropped++;
  }
}

void loop() {
  const uint32_t start = micros();
  if ((int32_t)(start - g_next_tick_us) < 0) return;  // idle (GPIOR0 = 0)

  PHASE(PHASE_SENSORS);
  const uint32_t now_ms = millis();
  const uint32_t t_sample = micros();
  const uint16_t flags = read_sensors(now_ms);
  const I2cCounters* bus = i2c_counters();  // Q's i2c_timeouts, i2c_nacks, bus_clears
  g_tel.i2c_timeouts = bus->timeouts;
  g_tel.i2c_nacks = bus->nacks;
  g_tel.bus_clears = bus->clears;
  // (v3) H1: the gyrocompass heading (PROTOCOL.md "Heading"); stale after HDT_TIMEOUT_MS
  const uint8_t gyroc = g_proto.cal.heading_src > 0.5f;
  if (g_hdt_age < 254) g_hdt_age++;
  const uint8_t stale = gyroc && g_hdt_age > HDT_TIMEOUT_MS / (LOOP_PERIOD_US / 1000UL);
  g_est.hdt_on = gyroc && g_hdt_age != 255;
  g_tel.flags = (uint16_t)(flags | g_overrun | (bus->stuck ? FLAG_BUS_STUCK : 0) |
                          (g_proto.cal_default ? FLAG_CAL_DEFAULT : 0) |
                          (stale ? FLAG_HDT_STALE : 0));
  g_tel.latched |= g_tel.flags;

  clock_update(&g_clock, t_sample);
  if (!(flags & FLAGS_MPU_FAULT)) {  // phases 2 (attitude) and 3 (filters)
    float cond[N_CHANNELS];
    estimator_update_c(&g_est, g_raw, t_sample, !(flags & FLAGS_HMC_FAULT), cond);
    if (g_proto.estimator) {  // O1: the onboard estimator (started afresh when selected)
      if (!g_qf_running) qf_init(&g_qf);
      g_qf_running = 1;
      PHASE(PHASE_ONBOARD);
      // H1: sea mode (qfilter.h QF_SEA), no magnetometer
      qfilter_step(&g_qf, cond, g_est.dt, g_est.hdt_on ? QF_SEA : !(flags & FLAGS_HMC_FAULT));
      PHASE(PHASE_ONBOARD_ANGLES);
      qfilter_angles(&g_qf, &g_tel.roll, &g_tel.pitch, &g_tel.yaw);
    } else {
      g_qf_running = 0;
      g_tel.roll = g_est.roll;
      g_tel.pitch = g_est.pitch;
      g_tel.yaw = g_est.yaw;
    }
    g_tel.dt_us = (uint32_t)(g_est.dt * 1.0e6f + 0.5f);
    g_tel.t_sec = g_clock.sec;
    g_tel.t_usec = g_clock.usec;
  }
  if (g_proto.ob.active) {  // phase 5: onboard IK on this iteration's estimate (as F reports it)
    uint16_t us[3];
    if (pointing_step(&g_proto.ob, g_tel.roll, g_tel.pitch, g_tel.yaw,
                      !(flags & FLAGS_SENSOR_FAULT), us)) {
      servo_lead(g_servo_pos, us);  // (issue 19) the HS-422's deadband (servo_map.h)
      servo_set(us);
    }
  }

  PHASE(PHASE_SERIAL);
  Command cmd;
  if (g_parser.poll(now_ms, &cmd)) send_reply(&cmd);
  if (Serial.available() > 0) g_rx_ms = now_ms;
  else if (now_ms - g_rx_ms > CMD_TIMEOUT_MS) Serial.forget_gap();  // a loss then silence
  while (Serial.available() > 0) {
    const uint8_t b = (uint8_t)Serial.read();
    if (Serial.gap() && g_parser.lost(now_ms, &cmd)) send_reply(&cmd);  // the line lost bytes: E 9
    if (g_parser.feed(b, now_ms, &cmd)) send_reply(&cmd);
  }
  g_tel.rx_lost = Serial.lost();
  if (g_proto.hdt_new) {  // (v3) a valid HDT came: time-stamp it for the next iteration
    g_proto.hdt_new = 0;
    const float dt = g_hdt_age == 255 ? 1000.0f : (float)g_hdt_age * (LOOP_PERIOD_US * 1.0e-6f);
    g_hdt_age = 0;
    const float h = (float)g_proto.hdt_cdeg * 1.745329252e-4f;  // 0.01 deg -> rad
    g_est.hdt_yaw = wrap_pi(-h);  // the thesis's yaw (NWU) = -heading, for the next iteration
    // the onboard estimator's correction at once, here in phase 4 (after the IK: its cycles
    // do not delay the servo pulses, nor count in phase 6); ENU yaw = pi/2 - heading
    if (g_qf_running && g_proto.cal.heading_src > 0.5f) qf_heading(&g_qf, 1.57079632679490f - h, dt);
  }
  if (g_proto.stream_hz == 0) {
    g_stream_count = 0;
  } else if (++g_stream_count >= LOOP_HZ / g_proto.stream_hz) {
    g_stream_count = 0;
    if (!(flags & FLAG_MPU_NACK)) stream_row();
  }
  eeprom_service();
  bus_speed_update();
  g_tel.loops++;

  const uint32_t end = micros();
  if (end - start > LOOP_PERIOD_US) {  // overran: restart at the next point of the grid
    g_overrun = FLAG_OVERRUN;
    g_tel.overruns++;
    g_grid_us = g_next_tick_us;  // this iteration's slot: a grid point a few periods ago
    g_next_tick_us = next_grid_tick(end);
  } else {
    g_overrun = 0;
    g_next_tick_us += LOOP_PERIOD_US;
  }
  PHASE(PHASE_IDLE);
}
