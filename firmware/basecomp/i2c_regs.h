// Register-level I2C helpers over the Arduino Wire library (AVR only).
#ifndef BASECOMP_I2C_REGS_H
#define BASECOMP_I2C_REGS_H

#include <stdint.h>

// Write one register (START addr+W reg value STOP). Returns true when every byte was ACKed.
bool i2c_write_reg(uint8_t addr, uint8_t reg, uint8_t value);
// Set the register pointer, repeated START, read n bytes. True when all n bytes arrived.
bool i2c_read_regs(uint8_t addr, uint8_t reg, uint8_t* buf, uint8_t n);

#endif
