// Either magnetometer of a GY-87: the HMC5883L of the thesis (0x1E, "H43") or the QMC5883L of
// the clones (0x0D, chip id 0xFF), found at initialisation (PROTOCOL.md "Sensors").
#ifndef BASECOMP_MAGNETOMETER_H
#define BASECOMP_MAGNETOMETER_H

#include <stdint.h>

enum MagChip { MAG_NONE = 0, MAG_HMC5883L = 1, MAG_QMC5883L = 2 };

// Initialise the magnetometer: the HMC5883L's identification first (the thesis's bus traffic,
// byte for byte, when one is fitted); when 0x1E does not acknowledge, the QMC5883L. *chip is
// the chip that answered (MAG_NONE when neither did). Returns FLAG_HMC_* bits (0 = fine).
uint8_t mag_init(uint8_t* chip);
// Read X, Y, Z in HMC5883L counts (gain 1370) from the chip found by mag_init.
bool mag_read(uint8_t chip, int16_t out3[3]);
// "hmc5883l", "qmc5883l" or "none" (the I reply's mag= field).
const char* mag_name(uint8_t chip);

#endif
