// Register-level I2C master on the ATmega328P's TWI (AVR only): one tiny ISR, no
// buffers. Replaces the Arduino Wire library (same bus transactions, clocks and 25 ms timeout).
#ifndef BASECOMP_I2C_REGS_H
#define BASECOMP_I2C_REGS_H

#include <stdint.h>

// Enable the TWI (and the SDA/SCL pull-ups, as Wire.begin() does) at the clock hz.
void i2c_begin(uint32_t hz);
// Change the bus clock (between transactions): TWBR = (F_CPU / hz - 16) / 2, prescaler 1.
void i2c_set_clock(uint32_t hz);
// Write one register (START addr+W reg value STOP). Returns true when every byte was ACKed.
bool i2c_write_reg(uint8_t addr, uint8_t reg, uint8_t value);
// Set the register pointer, repeated START, read n bytes. True when all n bytes arrived.
bool i2c_read_regs(uint8_t addr, uint8_t reg, uint8_t* buf, uint8_t n);

#endif
