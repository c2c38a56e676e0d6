// The 2-state (angle, gyro bias) Kalman filter of Appendix C, statement by statement
// (kalmanFilterX/Y/Z: Q = diag(Q_angle^2, Q_gyro^2 * DT), in-place covariance update),
// i.e. thesis_lib.kalman.AngleKalman(form="thesis"), with an optional wrap to (-pi, pi] of
// the measurement, the innovation and the estimate for the yaw filter (wrap=True there).
// Pure code, float32.
#ifndef BASECOMP_KALMAN_H
#define BASECOMP_KALMAN_H

#include <stdint.h>

// Tuning of Appendix C / Sec. 5.3.1.
static const float KF_Q_ANGLE = 0.003f;
static const float KF_Q_GYRO = 0.03f;
static const float KF_R_ANGLE = 0.0529f;  // 0.23 * 0.23
static const float KF_P0 = 0.01f;         // XP_00 = XP_11 = 0.01

struct Kalman {
  float angle, bias;
  float P00, P01, P10, P11;
  uint8_t wrap;
};

void kalman_init(Kalman* k, bool wrap);
// One loop iteration: predict with the gyro rate over dt (s), update with the measured angle z.
float kalman_step(Kalman* k, float z, float rate, float dt);
// Wrap to (-pi, pi].
float wrap_pi(float a);

#endif
