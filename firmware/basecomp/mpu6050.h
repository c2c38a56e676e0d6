// MPU6050 (accelerometer + gyroscope) at 0x68, register level (AVR only).
#ifndef BASECOMP_MPU6050_H
#define BASECOMP_MPU6050_H

#include <stdint.h>

#define MPU6050_ADDR 0x68

// Identify (WHO_AM_I), wake, the full scale of firmware/hardware.json ("mpu6050": FS_SEL 3 =
// +-2000 deg/s, AFS_SEL 2 = +-8 g), aux master off, bypass on (exposes the HMC5883L on the bus).
// Returns the FLAG_MPU_* bits describing what failed (0 = fine).
uint8_t mpu6050_init(void);
// Read accel X,Y,Z and gyro X,Y,Z counts (14-byte burst from ACCEL_XOUT_H, temperature
// skipped) into out6. Returns false on NACK / timeout / short read.
bool mpu6050_read(int16_t out6[6]);

#endif
