#include "size_opt.h"  // first: the size options (size_opt.h)
#include "pointing.h"

#include <math.h>

#include "phase.h"
#include "config.h"

static const float CDEG_TO_RAD = 3.14159265358979f / 18000.0f;

void pointing_init(Pointing* ob) {
  ob->active = 0;
  ob->pflags = 0;
  ob->yaw_cdeg = ob->elev_cdeg = 0;
  ik_target(&ob->target, 0.0f, 0.0f);
  ob->theta[0] = ob->theta[1] = ob->theta[2] = 0.0f;
  ob->solves = 0;
}

void pointing_set_target(Pointing* ob, int16_t yaw_cdeg, int16_t elev_cdeg, const float theta_now[3]) {
  ob->yaw_cdeg = yaw_cdeg;
  ob->elev_cdeg = elev_cdeg;
  // Table 6's convention: Yaw_e about z up, elevation above the horizon = -pitch_e (Eq 2.7)
  ik_target(&ob->target, (float)yaw_cdeg * CDEG_TO_RAD, -(float)elev_cdeg * CDEG_TO_RAD);
  for (uint8_t i = 0; i < 3; i++) ob->theta[i] = theta_now[i];
  ob->active = 1;
  ob->pflags &= (uint8_t)~(PF_UNREACHABLE | PF_HOLD);
}

uint16_t servo_pulse_from_rad(float theta) {
  const float half_pi = 1.57079632679490f;
  if (!(theta > -half_pi)) theta = -half_pi;  // NaN too: a defined, in-range pulse
  if (theta > half_pi) theta = half_pi;
  // 1472 us at 0, 1856 us per pi rad, joint +90 deg -> 544 us
  const float us = 1472.0f - theta * (1856.0f / 3.14159265358979f);
  return (uint16_t)(us + 0.5f);
}

uint8_t pointing_step(Pointing* ob, float roll, float pitch, float yaw, uint8_t sensors_ok,
                     uint16_t us[3]) {
  if (!ob->active) return 0;
  if (!sensors_ok) {
    ob->pflags |= PF_HOLD;
    return 0;
  }
  PHASE(PHASE_IK);
  ob->pflags &= (uint8_t)~PF_HOLD;
  IkLimits lim;
  ik_limits_default(&lim);
  float th[3];
  const uint8_t f = ik_solve(&ob->target, roll, pitch, yaw, ob->theta, &lim, th);
  if (f & IK_UNREACHABLE) ob->pflags |= PF_UNREACHABLE;
  else ob->pflags &= (uint8_t)~PF_UNREACHABLE;
  ob->solves++;
  for (uint8_t i = 0; i < 3; i++) {
    ob->theta[i] = th[i];
    us[i] = servo_pulse_from_rad(th[i]);
  }
  return 1;
}

uint8_t crc8(const uint8_t* p, uint8_t n) {
  uint8_t c = 0;
  for (uint8_t i = 0; i < n; i++) {
    c ^= p[i];
    for (uint8_t b = 0; b < 8; b++) c = (uint8_t)((c & 0x80) ? (c << 1) ^ 0x07 : c << 1);
  }
  return c;
}

void pointing_encode(const Pointing* ob, uint8_t rec[EE_RECORD_LEN]) {
  rec[0] = EE_MAGIC;
  rec[1] = EE_LAYOUT;
  rec[2] = ob->active;
  rec[3] = (uint8_t)((uint16_t)ob->yaw_cdeg & 0xFF);
  rec[4] = (uint8_t)((uint16_t)ob->yaw_cdeg >> 8);
  rec[5] = (uint8_t)((uint16_t)ob->elev_cdeg & 0xFF);
  rec[6] = (uint8_t)((uint16_t)ob->elev_cdeg >> 8);
  rec[7] = crc8(rec, EE_RECORD_LEN - 1);
}

uint8_t pointing_decode(const uint8_t rec[EE_RECORD_LEN], uint8_t* mode, int16_t* yaw_cdeg,
                       int16_t* elev_cdeg) {
  uint8_t blank = 1;
  for (uint8_t i = 0; i < EE_RECORD_LEN; i++) blank &= rec[i] == 0xFF;
  if (blank) return 0;
  if (rec[0] != EE_MAGIC || rec[1] != EE_LAYOUT || crc8(rec, EE_RECORD_LEN - 1) != rec[7]) return 2;
  const int16_t y = (int16_t)(uint16_t)(rec[3] | (uint16_t)rec[4] << 8);
  const int16_t e = (int16_t)(uint16_t)(rec[5] | (uint16_t)rec[6] << 8);
  if (rec[2] > 1 || y < -T_YAW_MAX_CDEG || y > T_YAW_MAX_CDEG || e < -T_ELEV_MAX_CDEG ||
      e > T_ELEV_MAX_CDEG)
    return 2;
  *mode = rec[2];
  *yaw_cdeg = y;
  *elev_cdeg = e;
  return 1;
}
