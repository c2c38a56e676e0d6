#include "size_opt.h"  // first: the size options (size_opt.h)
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
  lever_init(&e->lever);
  e->hdt_on = 0;
  e->hdt_yaw = 0.0f;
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
  attitude_condition_cal(raw, e->cal, c);  // (calib_thesis: Eq 5.1 bit for bit)
  const float dt = seconds_since(t_us, e->last_rp_us, e->have_rp);
  // (issue 19) the accelerometer as at the ship's motion centre (nothing when r = 0)
  lever_compensate(&e->lever, e->cal->lever, c + GX, dt, c + AX);
  attitude_tilt(c, &e->z_roll, &e->z_pitch);
  if (e->hdt_on) {  // H1: the gyrocompass heading, dead-reckoned by the yaw rate since it came
    e->hdt_yaw = wrap_pi(e->hdt_yaw + dt * c[GZ]);
    e->z_yaw = e->hdt_yaw;
    mag_ok = 1;
  } else if (mag_ok) {
    e->z_yaw = attitude_yaw(c, e->z_roll, e->z_pitch);
  }

  PHASE(PHASE_FILTERS);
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
