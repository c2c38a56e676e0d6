#include "size_opt.h"  // first: the size options (size_opt.h)
#include "qfilter_step.h"

#include "kalman.h"  // wrap_pi

void qfilter_step(QFilter* f, const float c[N_CHANNELS], float dt, uint8_t mag_ok) {
  qf_update(f, c + GX, c + AX, c + MX, mag_ok, dt);
}

void qfilter_angles(const QFilter* f, float* roll, float* pitch, float* yaw) {
  float yaw_enu;
  qf_euler(f, roll, pitch, &yaw_enu);
  *yaw = wrap_pi(yaw_enu - 1.57079632679490f);
}
