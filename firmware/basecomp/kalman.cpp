#include "size_opt.h"  // first: the size options (size_opt.h)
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

// The covariance part of one step, statement by statement as the sketch (in place: XP_10 and
// XP_11 use the already updated XP_00 and XP_01); state-independent.
static void kalman_cov(const float P[4], float DT, float Pn[4], float* K0, float* K1) {
  // XP_00 += - DT * (XP_10 + XP_01) + XP_11 * DT * DT + Q_angle * Q_angle;
  const float q00 = KF_Q_ANGLE * KF_Q_ANGLE;
  const float q11 = KF_Q_GYRO * KF_Q_GYRO * DT;
  float P00 = P[0] + ((-DT) * (P[2] + P[1]) + P[3] * DT * DT + q00);
  // XP_01 += - DT * XP_11;  XP_10 += - DT * XP_11;  XP_11 += + Q_gyro * Q_gyro * DT;
  float P01 = P[1] + (-DT) * P[3];
  float P10 = P[2] + (-DT) * P[3];
  float P11 = P[3] + q11;
  // S = XP_00 + R_angle;  K_0 = XP_00 / S;  K_1 = XP_10 / S;
  const float S = P00 + KF_R_ANGLE;
  *K0 = P00 / S;
  *K1 = P10 / S;
  P00 = P00 - *K0 * P00;
  P01 = P01 - *K0 * P01;
  P10 = P10 - *K1 * P00;
  P11 = P11 - *K1 * P01;
  Pn[0] = P00;
  Pn[1] = P01;
  Pn[2] = P10;
  Pn[3] = P11;
}

static uint8_t same_bits(const float* a, const float* b, uint8_t n) {
  const uint8_t* x = (const uint8_t*)a;
  const uint8_t* y = (const uint8_t*)b;
  for (uint8_t i = 0; i < n * 4u; i++)
    if (x[i] != y[i]) return 0;
  return 1;
}

float kalman_step(Kalman* k, float z, float rate, float DT) {
  return kalman_step_shared(k, z, rate, DT, nullptr);
}

float kalman_step_shared(Kalman* k, float z, float rate, float DT, KalmanShare* sh) {
  if (k->wrap) z = wrap_pi(z);
  // KFangleX += DT * (gyroRate - x_bias);
  k->angle = k->angle + DT * (rate - k->bias);
  const float P[4] = {k->P00, k->P01, k->P10, k->P11};
  float Pn[4], K0, K1;
  if (sh && sh->valid && same_bits(P, sh->P, 4) && same_bits(&DT, &sh->dt, 1)) {
    for (uint8_t i = 0; i < 4; i++) Pn[i] = sh->Pn[i];
    K0 = sh->K0;
    K1 = sh->K1;
  } else {
    kalman_cov(P, DT, Pn, &K0, &K1);
    if (sh) {
      for (uint8_t i = 0; i < 4; i++) {
        sh->P[i] = P[i];
        sh->Pn[i] = Pn[i];
      }
      sh->dt = DT;
      sh->K0 = K0;
      sh->K1 = K1;
      sh->valid = 1;
    }
  }
  // y = accAngleX - KFangleX;  KFangleX += K_0 * y;  x_bias += K_1 * y;
  float y = z - k->angle;
  if (k->wrap) y = wrap_pi(y);
  k->angle = k->angle + K0 * y;
  k->bias = k->bias + K1 * y;
  if (k->wrap) k->angle = wrap_pi(k->angle);
  k->P00 = Pn[0];
  k->P01 = Pn[1];
  k->P10 = Pn[2];
  k->P11 = Pn[3];
  return k->angle;
}
