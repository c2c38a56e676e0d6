#include "attitude.h"

#include <math.h>

#include "calib.h"

void attitude_condition(const int16_t raw[N_CHANNELS], float out[N_CHANNELS]) {
  out[AX] = ((float)raw[AX] - 200.0f) / 16400.0f;
  out[AY] = ((float)raw[AY] - 200.0f) / 16500.0f;
  out[AZ] = ((float)raw[AZ] + 800.0f) / 16600.0f;
  out[GX] = (float)raw[GX] / 2500.0f;
  out[GY] = (float)raw[GY] / 2500.0f;
  out[GZ] = (float)raw[GZ] / 2500.0f;
  out[MX] = ((float)raw[MX] + 390.0f) / 354.0f;
  out[MY] = ((float)raw[MY] - 302.0f) / 365.0f;
  out[MZ] = ((float)raw[MZ] + 302.0f) / 348.0f;
}

void attitude_condition_cal(const int16_t raw[N_CHANNELS], const Calibration* cal,
                            float out[N_CHANNELS]) {
  static const float acc_gain[3] = {16400.0f, 16500.0f, 16600.0f};
  static const float mag_gain[3] = {354.0f, 365.0f, 348.0f};
  float d[3];
  for (uint8_t i = 0; i < 3; i++) {
    out[AX + i] = cal->acc_scale[i] * (((float)raw[AX + i] - cal->acc_off[i]) / acc_gain[i]);
    out[GX + i] = ((float)raw[GX + i] - cal->gyro_bias[i]) / 2500.0f;
    d[i] = ((float)raw[MX + i] - cal->mag_off[i]) / mag_gain[i];
  }
  for (uint8_t i = 0; i < 3; i++) {
    const float* s = cal->soft + 3 * i;
    out[MX + i] = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
  }
}

void attitude_tilt(const float c[N_CHANNELS], float* roll, float* pitch) {
  *roll = atan2f(c[AY], c[AZ]);
  *pitch = atan2f(-c[AX], sqrtf(c[AZ] * c[AZ] + c[AY] * c[AY]));
}

float attitude_yaw(const float c[N_CHANNELS], float roll, float pitch) {
  const float sr = sinf(roll), cr = cosf(roll);
  const float sp = sinf(pitch), cp = cosf(pitch);
  return atan2f(c[MZ] * sr - c[MY] * cr, c[MX] * cp + c[MY] * sp * sr + c[MZ] * sp * cr);
}
