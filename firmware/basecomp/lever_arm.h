// Lever-arm compensation (issue 19): an accelerometer fixed at r (m, body frame) from the
// ship's motion centre reads, on top of what it would read at the centre, the tangential
// and centripetal accelerations of the body's rotation,
//     f(r) = f(0) + alpha x r + w x (w x r)        (alpha = dw/dt, body frame),
// as marine motion sensors remove them. w is the bias-corrected gyro (rad/s); alpha is the
// difference of successive gyro readings over dt, low-passed (first order, LEVER_TAU_ALPHA:
// the difference of two noisy readings is noise / dt), computed as (w - w_lp) / tau with w_lp
// the gyro low-passed by the same filter (the same recursion: alpha_k = alpha_k-1 +
// (dw - dt alpha_k-1) / (tau + dt)). Pure code, float32; mirrored by
// thesis_lib.sensors.lever_arm.compensate and checked against it (tests/test_lever_arm.py).
#ifndef BASECOMP_LEVER_ARM_H
#define BASECOMP_LEVER_ARM_H

#include <stdint.h>

#include "hw_facts.h"

// s: low-pass time constant of the angular acceleration. The gyro's white noise differenced at
// 50 Hz is ~0.03 rad/s^2 (MPU6050, 0.005 deg/s/sqrt(Hz)), 0.05 g at 15 m; 0.1 s cuts it to a
// third for a lag of 4.5 deg at an 8 s roll period.
#define LEVER_TAU_ALPHA 0.1f
#define LEVER_G0 ((float)HW_UNITS_STANDARD_GRAVITY_M_S2)  // m/s^2 per g: the channels are in g

struct LeverArm {
  float w_lp[3];  // the gyro low-passed over LEVER_TAU_ALPHA (rad/s): the low-passed angular
                  // acceleration is (w - w_lp) / tau, one state instead of two (SRAM)
  uint8_t have;   // w_lp valid
};

void lever_init(LeverArm* l);
// Remove alpha x r + w x (w x r) from a (g) in place. r all zero: nothing at all is done
// (a and the state untouched: the behaviour without a lever arm, bit for bit). A first step:
// alpha is 0; dt (s) <= 0: the low-pass holds. alpha (rad/s^2) is written when not NULL.
void lever_compensate(LeverArm* l, const float r[3], const float w[3], float dt, float a[3],
                      float* alpha = 0);

#endif
