// The 2-state (angle, gyro bias) Kalman filter of Appendix C, statement by statement
// (kalmanFilterX/Y/Z: Q = diag(Q_angle^2, Q_gyro^2 * DT), in-place covariance update),
// i.e. thesis_lib.estimators.kalman.AngleKalman(form="thesis"), with an optional wrap to (-pi, pi] of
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

// The covariance recursion does not depend on the measurements: filters with the same P and
// DT get the same new P and gains. A KalmanShare remembers one (P, DT) -> (P', K0, K1) step so
// that the next filter with bitwise the same P and DT reuses it (the sketch's three filters all
// start at P0 and, in normal running, step with the same DT): the same numbers, fewer cycles.
struct KalmanShare {
  float P[4], dt;      // input of the remembered step
  float Pn[4], K0, K1;  // its result
  uint8_t valid;
};

void kalman_init(Kalman* k, bool wrap);
// One loop iteration: predict with the gyro rate over dt (s), update with the measured angle z.
float kalman_step(Kalman* k, float z, float rate, float dt);
// The same, reusing / remembering the covariance step in *share (nullptr: kalman_step).
float kalman_step_shared(Kalman* k, float z, float rate, float dt, KalmanShare* share);
// Wrap to (-pi, pi].
float wrap_pi(float a);

#endif
