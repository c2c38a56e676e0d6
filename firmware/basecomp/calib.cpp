#include "size_opt.h"  // first: the size options (size_opt.h)
#include "calib.h"

#ifdef __AVR__
#include <avr/pgmspace.h>
#else
#define PROGMEM
#define memcpy_P memcpy
#endif
#include <math.h>
#include <string.h>

// The thesis's values (the sketch's Eq 5.1 constants, identity soft iron, no lever arm), kept
// in flash and copied (a field-by-field initialisation took 250 B of code; this takes ~120).
static const Calibration THESIS_CAL PROGMEM = {
    {200.0f, 200.0f, -800.0f}, {1.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f},
    {-390.0f, 302.0f, -302.0f}, {1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f},
    {0.0f, 0.0f, 0.0f}, 0.0f};

void calib_thesis(Calibration* c) { memcpy_P(c, &THESIS_CAL, sizeof(Calibration)); }

uint16_t crc16_ccitt_false(const uint8_t* p, uint8_t n) {
  uint16_t crc = 0xFFFF;
  for (uint8_t i = 0; i < n; i++) {
    crc ^= (uint16_t)p[i] << 8;
    for (uint8_t b = 0; b < 8; b++)
      crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
  }
  return crc;
}

// The floats in record order (the struct's order, checked by CAL_N_FLOATS).
static float* cal_floats(Calibration* c) { return c->acc_off; }
static_assert(sizeof(Calibration) == 4 * CAL_N_FLOATS, "Calibration: 25 packed floats");

void calib_encode(const Calibration* c, uint8_t rec[CAL_RECORD_LEN]) {
  rec[0] = CAL_MAGIC;
  rec[1] = CAL_LAYOUT;
  const float* f = cal_floats(const_cast<Calibration*>(c));
  for (uint8_t i = 0; i < CAL_N_FLOATS; i++) {
    uint32_t u;
    memcpy(&u, &f[i], 4);
    for (uint8_t k = 0; k < 4; k++) rec[2 + 4 * i + k] = (uint8_t)(u >> (8 * k));
  }
  const uint16_t crc = crc16_ccitt_false(rec, CAL_RECORD_LEN - 2);
  rec[CAL_RECORD_LEN - 2] = (uint8_t)(crc & 0xFF);
  rec[CAL_RECORD_LEN - 1] = (uint8_t)(crc >> 8);
}

uint8_t calib_decode(const uint8_t rec[CAL_RECORD_LEN], Calibration* c) {
  uint8_t all_ff = 1;
  for (uint8_t i = 0; i < CAL_RECORD_LEN; i++)
    if (rec[i] != 0xFF) all_ff = 0;
  if (all_ff) return 0;
  const uint16_t crc = (uint16_t)(rec[CAL_RECORD_LEN - 2] | (rec[CAL_RECORD_LEN - 1] << 8));
  if (rec[0] != CAL_MAGIC || rec[1] != CAL_LAYOUT ||
      crc != crc16_ccitt_false(rec, CAL_RECORD_LEN - 2))
    return 2;
  Calibration tmp;
  float* f = cal_floats(&tmp);
  for (uint8_t i = 0; i < CAL_N_FLOATS; i++) {
    uint32_t u = 0;
    for (uint8_t k = 0; k < 4; k++) u |= (uint32_t)rec[2 + 4 * i + k] << (8 * k);
    memcpy(&f[i], &u, 4);
    if (!isfinite(f[i])) return 2;
  }
  *c = tmp;
  return 1;
}

float* calib_field(Calibration* c, uint8_t field) {
  switch (field) {
    case 0: return c->acc_off;
    case 1: return c->acc_scale;
    case 2: return c->gyro_bias;
    case 3: return c->mag_off;
    case 4: case 5: case 6: return c->soft + 3 * (field - 4);
    default: return c->lever;
  }
}

uint8_t calib_field_digits(uint8_t field) {
  return (field == 0 || field == 2 || field == 3) ? 2 : field == 7 ? 3 : 6;
}

float calib_field_limit(uint8_t field) {
  return (field == 0 || field == 2 || field == 3) ? 32768.0f : 100.0f;
}
