// Base attitude estimator: raw counts -> attitude (attitude.h) -> three Kalman filters
// (kalman.h; roll and yaw wrapped to (-pi, pi]). DT = time since that filter's previous step, measured from the
// read timestamps (the first step uses the loop period). Pure code, shared by the firmware
// loop and the host cross-check against thesis_lib (firmware/host/hostcheck.cpp).
#ifndef BASECOMP_ESTIMATOR_H
#define BASECOMP_ESTIMATOR_H

#include <stdint.h>

#include "attitude.h"
#include "kalman.h"
#include "lever_arm.h"

struct Calibration;

struct Estimator {
  const Calibration* cal;  // the conditioning's calibration (calib.h): set it after estimator_init
                           // (calib_thesis gives Eq 5.1 bit for bit)
  Kalman kf_roll, kf_pitch, kf_yaw;
  uint32_t last_rp_us, last_yaw_us;
  uint8_t have_rp, have_yaw;
  float roll, pitch, yaw;  // filtered estimates (rad)
  float z_roll, z_pitch, z_yaw;  // last measured angles (rad)
  float dt;                // DT of the last roll/pitch step (s)
  LeverArm lever;          // (issue 19) lever-arm compensation state (cal->lever: the arm)
  // (protocol 3, H1) gyrocompass heading: with hdt_on the yaw filter's measurement is hdt_yaw
  // (rad, the thesis's NWU yaw = -heading), dead-reckoned with the yaw rate between sentences
  // and after they stop (HDT_STALE), instead of the magnetometer's Eq 3.11 yaw
  uint8_t hdt_on;
  float hdt_yaw;
};

void estimator_init(Estimator* e);
// One iteration with raw counts read at t_us (micros()). The MPU6050 data must be valid;
// mag_ok = 0 skips the yaw filter (its estimate is held).
void estimator_update(Estimator* e, const int16_t raw[N_CHANNELS], uint32_t t_us, uint8_t mag_ok);
// The same with the conditioned channels written to cond (attitude_condition of raw), for the
// onboard estimator to reuse.
void estimator_update_c(Estimator* e, const int16_t raw[N_CHANNELS], uint32_t t_us,
                        uint8_t mag_ok, float cond[N_CHANNELS]);

#endif
