// QMC5883L magnetometer at 0x0D (the chip most GY-87 clones carry since Honeywell discontinued
// the HMC5883L), register level, reached through the MPU6050's bypass as the HMC5883L.
// Its counts are rescaled to the HMC5883L's (gain 1370 LSB/Ga) so that the rest of the
// firmware (conditioning, health checks, stream rows) sees the same units with either chip.
#ifndef BASECOMP_QMC5883L_H
#define BASECOMP_QMC5883L_H

#include <stdint.h>

#define QMC5883L_ADDR 0x0D
#define QMC5883L_CHIP_ID 0xFF  // register 0x0D

// Counts per gauss: the QMC5883L at +-2 G (RNG = 00) and the HMC5883L at gain 1370.
#define QMC_LSB_PER_G 12000L
#define HMC_LSB_PER_G 1370L

// A QMC5883L count (+-2 G range) in HMC5883L counts (gain 1370), rounded half away from
// zero; outside the HMC5883L's 12-bit range [-2048, 2047] (or with the chip's overflow bit)
// it is the HMC5883L's overflow value -4096. Pure: host-checked.
int16_t qmc_to_hmc(int16_t qmc_counts, uint8_t overflow);

// 1 when a chip answers at 0x0D with chip id 0xFF; 0 when nothing acknowledges; 2 when a
// chip answers with another id.
uint8_t qmc5883l_probe(void);
// SET/RESET period (0x0B) = 0x01 as the datasheet asks, control 1 (0x09) = 0x05: oversampling
// 512, +-2 G, 50 Hz, continuous. Returns FLAG_HMC_* bits (0 = fine).
uint8_t qmc5883l_init(void);
// Read X, Y, Z (little-endian at 0x00) and the status (0x06) in one transaction; the words
// rescaled with qmc_to_hmc. False on NACK / timeout / short read.
bool qmc5883l_read(int16_t out3[3]);

#endif
