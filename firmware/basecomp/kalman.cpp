#include "kalman.h"

static const float KF_PI = 3.14159265358979f;
static const float KF_TWO_PI = 6.28318530717959f;

float wrap_pi(float a) {
  // Inputs are at most a few turns outside the interval (atan2 outputs, their differences,
  // one filter step): reduce by whole turns. A non-finite input is returned unchanged.
  if (!(a > -1.0e6f && a < 1.0e6f)) return a;
  while (a > KF_PI) a -= KF_TWO_PI;
  while (a <= -KF_PI) a += KF_TWO_PI;
  return a;
}

void kalman_init(Kalman* k, bool wrap) {
  k->angle = 0.0f;
  k->bias = 0.0f;
  k->P00 = KF_P0;
  k->P01 = 0.0f;
  k->P10 = 0.0f;
  k->P11 = KF_P0;
  k->wrap = wrap ? 1 : 0;
}

float kalman_step(Kalman* k, float z, float rate, float DT) {
  if (k->wrap) z = wrap_pi(z);
  // KFangleX += DT * (gyroRate - x_bias);
  k->angle = k->angle + DT * (rate - k->bias);
  // XP_00 += - DT * (XP_10 + XP_01) + XP_11 * DT * DT + Q_angle * Q_angle;
  const float q00 = KF_Q_ANGLE * KF_Q_ANGLE;
  const float q11 = KF_Q_GYRO * KF_Q_GYRO * DT;
  k->P00 = k->P00 + ((-DT) * (k->P10 + k->P01) + k->P11 * DT * DT + q00);
  // XP_01 += - DT * XP_11;  XP_10 += - DT * XP_11;  XP_11 += + Q_gyro * Q_gyro * DT;
  k->P01 = k->P01 + (-DT) * k->P11;
  k->P10 = k->P10 + (-DT) * k->P11;
  k->P11 = k->P11 + q11;
  // y = accAngleX - KFangleX;  S = XP_00 + R_angle;  K_0 = XP_00 / S;  K_1 = XP_10 / S;
  float y = z - k->angle;
  if (k->wrap) y = wrap_pi(y);
  const float S = k->P00 + KF_R_ANGLE;
  const float K0 = k->P00 / S;
  const float K1 = k->P10 / S;
  // KFangleX += K_0 * y;  x_bias += K_1 * y;
  k->angle = k->angle + K0 * y;
  k->bias = k->bias + K1 * y;
  if (k->wrap) k->angle = wrap_pi(k->angle);
  // In place, as the sketch: XP_10 and XP_11 use the already updated XP_00 and XP_01.
  k->P00 = k->P00 - K0 * k->P00;
  k->P01 = k->P01 - K0 * k->P01;
  k->P10 = k->P10 - K1 * k->P00;
  k->P11 = k->P11 - K1 * k->P01;
  return k->angle;
}
