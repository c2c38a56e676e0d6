// Register-level I2C master on the ATmega328P's TWI (AVR only): one tiny ISR, no
// buffers. Replaces the Arduino Wire library (same bus transactions, clocks and 25 ms timeout).
#ifndef BASECOMP_I2C_REGS_H
#define BASECOMP_I2C_REGS_H

#include <stdint.h>

// Bus counters since boot (PROTOCOL.md "Q", protocol 3) and the bus-stuck state.
struct I2cCounters {
  uint32_t timeouts;  // bus steps that did not finish within 25 ms (the TWI was reset)
  uint32_t nacks;     // transactions a slave did not acknowledge (or a short read), no timeout
  uint32_t clears;    // bus clears that found SDA held low and clocked SCL
  uint8_t stuck;      // 1: the last bus clear could not free SDA (flag BUS_STUCK)
};
const I2cCounters* i2c_counters(void);

// The I2C bus clear of NXP UM10204 section 3.1.16: with the TWI disabled, when SDA (PC4) is
// held low, clock SCL (PC5) up to nine times until SDA is released, then send a STOP; the TWI
// is enabled again afterwards. Nothing happens on the pins when SDA is high. Returns 1 when
// the bus is free. Called by i2c_begin and after a timed-out or failed transaction.
uint8_t i2c_bus_clear(void);

// Enable the TWI (and the SDA/SCL pull-ups, as Wire.begin() does) at the clock hz.
void i2c_begin(uint32_t hz);
// Change the bus clock (between transactions): TWBR = (F_CPU / hz - 16) / 2, prescaler 1.
void i2c_set_clock(uint32_t hz);
// Write one register (START addr+W reg value STOP). Returns true when every byte was ACKed.
bool i2c_write_reg(uint8_t addr, uint8_t reg, uint8_t value);
// Set the register pointer, repeated START, read n bytes. True when all n bytes arrived.
bool i2c_read_regs(uint8_t addr, uint8_t reg, uint8_t* buf, uint8_t n);

#endif
