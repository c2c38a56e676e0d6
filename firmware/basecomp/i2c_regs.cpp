#include "i2c_regs.h"

#include <Wire.h>

bool i2c_write_reg(uint8_t addr, uint8_t reg, uint8_t value) {
  Wire.beginTransmission(addr);
  Wire.write(reg);
  Wire.write(value);
  return Wire.endTransmission(true) == 0;
}

bool i2c_read_regs(uint8_t addr, uint8_t reg, uint8_t* buf, uint8_t n) {
  Wire.beginTransmission(addr);
  Wire.write(reg);
  // no STOP: a repeated START follows. On a NACK the TWI driver sends STOP itself; on a bus
  // timeout Wire resets the TWI hardware (setWireTimeout(..., true)).
  if (Wire.endTransmission(false) != 0) return false;
  const uint8_t got = Wire.requestFrom(addr, n, (uint8_t) true);
  uint8_t i = 0;
  while (Wire.available() && i < n) buf[i++] = (uint8_t)Wire.read();
  while (Wire.available()) Wire.read();
  return got == n && i == n;
}
