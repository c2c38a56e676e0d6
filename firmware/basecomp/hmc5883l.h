// HMC5883L magnetometer at 0x1E (reached through the MPU6050's bypass), register level.
#ifndef BASECOMP_HMC5883L_H
#define BASECOMP_HMC5883L_H

#include <stdint.h>

#define HMC5883L_ADDR 0x1E

// Identify ("H43" in registers 10-12), 8-sample average at 15 Hz, gain 1370 LSB/Ga
// (the thesis's HMC5883L_GAIN_1370), continuous mode. Returns FLAG_HMC_* bits (0 = fine).
uint8_t hmc5883l_init(void);
// Read X, Y, Z counts (the chip's order is X, Z, Y). False on NACK / timeout / short read.
bool hmc5883l_read(int16_t out3[3]);

#endif
