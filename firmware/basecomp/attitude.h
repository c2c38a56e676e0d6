// Attitude from raw GY-87 counts: conditioning (Eq 5.1, the Appendix C sketch's constants),
// roll/pitch from the accelerometer (Eq 3.6-3.7), tilt-compensated yaw (Eq 3.11).
// Pure code (float32 on the host and on the AVR), checked against thesis_lib.sensors.attitude.
#ifndef BASECOMP_ATTITUDE_H
#define BASECOMP_ATTITUDE_H

#include <stdint.h>

// Index of each raw / conditioned channel in the arrays below.
enum { AX = 0, AY, AZ, GX, GY, GZ, MX, MY, MZ, N_CHANNELS };

// Eq 5.1, V = (V_adc - V_os) / gain with the sketch's constants:
// AcX=(AX-200)/16400 AcY=(AY-200)/16500 AcZ=(AZ+800)/16600,
// MgX=(MX+390)/354 MgY=(MY-302)/365 MgZ=(MZ+302)/348; but the gyro with the MPU6050 datasheet's
// 131 LSB/(deg/s) at the thesis's +-250 deg/s: Gy = G / 7505.7 rad/s (HW_GY87_GYRO_COUNTS_PER_RAD_S,
// G = the chip's +-2000 deg/s word x 8). The sketch's Gy = G/2500 is the thesis's erratum: on a
// real chip it decodes 3.0x the true rate. Both estimators (the thesis's Kalman path and the
// onboard quaternion filter, O0/O1) take their rates from here.
void attitude_condition(const int16_t raw[N_CHANNELS], float out[N_CHANNELS]);

struct Calibration;
// The same with a board's calibration (calib.h, protocol 3):
//   Ac_i = acc_scale_i (A_i - acc_off_i) / (16400, 16500, 16600)_i,  Gy_i = (G_i - gyro_bias_i) / 7505.7,
//   Mg = soft * d,  d_i = (M_i - mag_off_i) / (354, 365, 348)_i.
// With the thesis's values (calib_thesis) it gives attitude_condition's numbers bit for bit.
void attitude_condition_cal(const int16_t raw[N_CHANNELS], const Calibration* cal,
                            float out[N_CHANNELS]);

// Eq 3.7 roll = atan2(AcY, AcZ); Eq 3.6 pitch = atan2(-AcX, sqrt(AcZ^2 + AcY^2)) (rad).
void attitude_tilt(const float cond[N_CHANNELS], float* roll, float* pitch);

// Eq 3.11 yaw = atan2(MgZ sin(roll) - MgY cos(roll),
//                     MgX cos(pitch) + MgY sin(pitch) sin(roll) + MgZ sin(pitch) cos(roll)).
float attitude_yaw(const float cond[N_CHANNELS], float roll, float pitch);

#endif
