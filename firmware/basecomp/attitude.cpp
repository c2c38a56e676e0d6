#include "attitude.h"

#include <math.h>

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

void attitude_tilt(const float c[N_CHANNELS], float* roll, float* pitch) {
  *roll = atan2f(c[AY], c[AZ]);
  *pitch = atan2f(-c[AX], sqrtf(c[AZ] * c[AZ] + c[AY] * c[AY]));
}

float attitude_yaw(const float c[N_CHANNELS], float roll, float pitch) {
  const float sr = sinf(roll), cr = cosf(roll);
  const float sp = sinf(pitch), cp = cosf(pitch);
  return atan2f(c[MZ] * sr - c[MY] * cr, c[MX] * cp + c[MY] * sp * sr + c[MZ] * sp * cr);
}
