// The onboard orientation estimator on the firmware's raw counts (PROTOCOL.md "O"): the
// sketch's conditioning (attitude.h, Eq 5.1) -> qfilter.h -> ZYX roll, pitch and a yaw in the
// thesis's convention (NWU, as Eq 3.11 and the Kalman filters report it), so that R, F and the
// pointing see the same angles whichever estimator is selected. Pure code.
#ifndef BASECOMP_QFILTER_STEP_H
#define BASECOMP_QFILTER_STEP_H

#include <stdint.h>

#include "attitude.h"
#include "qfilter.h"

// One loop iteration with the conditioned channels (attitude_condition, shared with the thesis
// estimator), the step dt (s) and mag_ok = 0 when the magnetometer is faulty (then gyro and
// accelerometer only).
void qfilter_step(QFilter* f, const float cond[N_CHANNELS], float dt, uint8_t mag_ok);
// roll, pitch (rad) and yaw (rad, NWU: ENU yaw - pi/2, wrapped to (-pi, pi]).
void qfilter_angles(const QFilter* f, float* roll, float* pitch, float* yaw);

#endif
