#include "size_opt.h"  // first: the size options (size_opt.h)
#include "hmc5883l.h"

#include "config.h"
#include "i2c_regs.h"

enum { REG_CONFIG_A = 0x00, REG_CONFIG_B = 0x01, REG_MODE = 0x02, REG_DATA_X_H = 0x03,
       REG_ID_A = 0x0A };

uint8_t hmc5883l_init(void) {
  uint8_t id[3] = {0, 0, 0};
  if (!i2c_read_regs(HMC5883L_ADDR, REG_ID_A, id, 3)) return FLAG_HMC_NACK;
  const uint8_t flags = (id[0] == 'H' && id[1] == '4' && id[2] == '3') ? 0 : FLAG_HMC_ID;
  bool ok = i2c_write_reg(HMC5883L_ADDR, REG_CONFIG_A, 0x70);  // 8 averaged, 15 Hz, normal
  ok = ok && i2c_write_reg(HMC5883L_ADDR, REG_CONFIG_B, 0x00);  // gain 1370 LSB/Ga
  ok = ok && i2c_write_reg(HMC5883L_ADDR, REG_MODE, 0x00);      // continuous
  return ok ? flags : (uint8_t)(flags | FLAG_HMC_NACK);
}

bool hmc5883l_read(int16_t out3[3]) {
  uint8_t b[6];
  if (!i2c_read_regs(HMC5883L_ADDR, REG_DATA_X_H, b, 6)) return false;
  out3[0] = (int16_t)(((uint16_t)b[0] << 8) | b[1]);  // X
  out3[2] = (int16_t)(((uint16_t)b[2] << 8) | b[3]);  // Z
  out3[1] = (int16_t)(((uint16_t)b[4] << 8) | b[5]);  // Y
  return true;
}
