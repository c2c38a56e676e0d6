#include "size_opt.h"  // first: the size options (size_opt.h)
#include "attitude.h"

#include <math.h>

#include "calib.h"
#include "hw_facts.h"

// The firmware's words (at the full scale mpu6050_init sets) as counts at the thesis's ranges,
// the counts Eq 5.1's constants and the calibration record are in: x 2^(AFS_SEL - 0) for the
// accelerometer (+-8 g -> +-2 g: x 4), x 2^(FS_SEL - 0) for the gyroscope (+-2000 -> +-250
// deg/s: x 8). Exact (an int32 shift; a float multiply by a power of two: the cheaper mix in
// flash), so the conditioned values keep their physical units.
#define ACC_SHIFT (HW_MPU6050_AFS_SEL - HW_MPU6050_THESIS_AFS_SEL)
#define GYRO_SHIFT (HW_MPU6050_FS_SEL - HW_MPU6050_THESIS_FS_SEL)
#define ACC_K ((float)(1 << ACC_SHIFT))
#define GYRO_K ((float)(1 << GYRO_SHIFT))
static inline float acc_counts(int16_t w) { return (float)((int32_t)w << ACC_SHIFT); }
static inline float gyro_counts(int16_t w) { return (float)w * GYRO_K; }
// The gyro's counts per rad/s at the thesis's +-250 deg/s: the datasheet's 131 LSB/(deg/s) x
// 180/pi = 7505.7 (hw_facts.h, derived from hardware.json's mpu6050 table), for both estimators;
// NOT the sketch's G/2500, the thesis's erratum, which decodes 3.0x the true rate.
#define GYRO_CPR ((float)HW_GY87_GYRO_COUNTS_PER_RAD_S)

void attitude_condition(const int16_t raw[N_CHANNELS], float out[N_CHANNELS]) {
  // (A 2^s - off) / gain = (A - off / 2^s) / (gain / 2^s), bit for bit (powers of two)
  out[AX] = ((float)raw[AX] - 200.0f / ACC_K) / (16400.0f / ACC_K);
  out[AY] = ((float)raw[AY] - 200.0f / ACC_K) / (16500.0f / ACC_K);
  out[AZ] = ((float)raw[AZ] + 800.0f / ACC_K) / (16600.0f / ACC_K);
  out[GX] = (float)raw[GX] * (GYRO_K / GYRO_CPR);
  out[GY] = (float)raw[GY] * (GYRO_K / GYRO_CPR);
  out[GZ] = (float)raw[GZ] * (GYRO_K / GYRO_CPR);
  out[MX] = ((float)raw[MX] + 390.0f) / 354.0f;
  out[MY] = ((float)raw[MY] - 302.0f) / 365.0f;
  out[MZ] = ((float)raw[MZ] + 302.0f) / 348.0f;
}

void attitude_condition_cal(const int16_t raw[N_CHANNELS], const Calibration* cal,
                            float out[N_CHANNELS]) {
  // the sketch's gains (Eq 5.1): 16400, 16500, 16600 = 16400 + 100 i, and the magnetometer's as
  // integers (exact in float32); 18 B less SRAM than two float tables (the stack is short)
  static const uint16_t mag_gain[3] = {354, 365, 348};
  float d[3];
  for (uint8_t i = 0; i < 3; i++) {
    out[AX + i] =
        cal->acc_scale[i] * ((acc_counts(raw[AX + i]) - cal->acc_off[i]) / (float)(16400 + 100 * i));
    // times the float32 reciprocal (folded by the compiler): three divisions fewer per loop
    // (~1 000 cycles); the Python mirror multiplies by the same float32
    out[GX + i] = (gyro_counts(raw[GX + i]) - cal->gyro_bias[i]) * (1.0f / GYRO_CPR);
    d[i] = ((float)raw[MX + i] - cal->mag_off[i]) / (float)mag_gain[i];
  }
  for (uint8_t i = 0; i < 3; i++) {
    const float* s = cal->soft + 3 * i;
    out[MX + i] = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
  }
}

void attitude_tilt(const float c[N_CHANNELS], float* roll, float* pitch) {
  *roll = atan2f(c[AY], c[AZ]);
  *pitch = atan2f(-c[AX], sqrtf(c[AZ] * c[AZ] + c[AY] * c[AY]));
}

float attitude_yaw(const float c[N_CHANNELS], float roll, float pitch) {
  const float sr = sinf(roll), cr = cosf(roll);
  const float sp = sinf(pitch), cp = cosf(pitch);
  return atan2f(c[MZ] * sr - c[MY] * cr, c[MX] * cp + c[MY] * sp * sr + c[MZ] * sp * cr);
}
