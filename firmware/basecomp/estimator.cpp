#include "estimator.h"

#include "calib.h"
#include "config.h"
#include "phase.h"

void estimator_init(Estimator* e) {
  e->cal = 0;
  // roll = atan2(AcY, AcZ) and yaw = atan2(...) live on the circle (a base turned past +-180
  // deg would give the thesis's filter a 2 pi innovation); pitch is in [-pi/2, pi/2]
  kalman_init(&e->kf_roll, true);
  kalman_init(&e->kf_pitch, false);
  kalman_init(&e->kf_yaw, true);
  e->last_rp_us = e->last_yaw_us = 0;
  e->have_rp = e->have_yaw = 0;
  e->roll = e->pitch = e->yaw = 0.0f;
  e->z_roll = e->z_pitch = e->z_yaw = 0.0f;
  e->dt = 0.0f;
}

static float seconds_since(uint32_t t_us, uint32_t since_us, uint8_t have) {
  return have ? (float)(uint32_t)(t_us - since_us) * 1.0e-6f : (float)LOOP_PERIOD_US * 1.0e-6f;
}

void estimator_update(Estimator* e, const int16_t raw[N_CHANNELS], uint32_t t_us, uint8_t mag_ok) {
  float c[N_CHANNELS];
  estimator_update_c(e, raw, t_us, mag_ok, c);
}

void estimator_update_c(Estimator* e, const int16_t raw[N_CHANNELS], uint32_t t_us,
                        uint8_t mag_ok, float c[N_CHANNELS]) {
  PHASE(PHASE_ATTITUDE);
  if (e->cal) attitude_condition_cal(raw, e->cal, c);
  else attitude_condition(raw, c);
  attitude_tilt(c, &e->z_roll, &e->z_pitch);
  if (mag_ok) e->z_yaw = attitude_yaw(c, e->z_roll, e->z_pitch);

  PHASE(PHASE_FILTERS);
  const float dt = seconds_since(t_us, e->last_rp_us, e->have_rp);
  // the sketch's order: Y (pitch), X (roll), Z (yaw); the filters are independent, and share
  // the (measurement-independent) covariance step when their P and DT are the same
  KalmanShare share;
  share.valid = 0;
  e->pitch = kalman_step_shared(&e->kf_pitch, e->z_pitch, c[GY], dt, &share);
  e->roll = kalman_step_shared(&e->kf_roll, e->z_roll, c[GX], dt, &share);
  e->dt = dt;
  e->last_rp_us = t_us;
  e->have_rp = 1;
  if (mag_ok) {
    e->yaw = kalman_step_shared(&e->kf_yaw, e->z_yaw, c[GZ],
                                seconds_since(t_us, e->last_yaw_us, e->have_yaw), &share);
    e->last_yaw_us = t_us;
    e->have_yaw = 1;
  }
}
