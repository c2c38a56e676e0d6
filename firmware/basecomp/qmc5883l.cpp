#include "size_opt.h"  // first: the size options (size_opt.h)
#include "qmc5883l.h"

#include "config.h"
#include "i2c_regs.h"

enum { REG_DATA_X_L = 0x00, REG_STATUS = 0x06, REG_CONTROL_1 = 0x09, REG_SET_RESET = 0x0B,
       REG_CHIP_ID = 0x0D };
enum { STATUS_OVL = 0x02 };

int16_t qmc_to_hmc(int16_t c, uint8_t overflow) {
  const int32_t p = (int32_t)c * HMC_LSB_PER_G;
  const int32_t h = QMC_LSB_PER_G / 2;
  const int32_t v = p >= 0 ? (p + h) / QMC_LSB_PER_G : -((-p + h) / QMC_LSB_PER_G);
  if (overflow || v < -2048 || v > 2047) return HMC_OVERFLOW_COUNT;
  return (int16_t)v;
}

#ifdef __AVR__
uint8_t qmc5883l_probe(void) {
  uint8_t id = 0;
  if (!i2c_read_regs(QMC5883L_ADDR, REG_CHIP_ID, &id, 1)) return 0;
  return id == QMC5883L_CHIP_ID ? 1 : 2;
}

uint8_t qmc5883l_init(void) {
  const uint8_t p = qmc5883l_probe();
  if (p == 0) return FLAG_HMC_NACK;
  const uint8_t flags = p == 1 ? 0 : FLAG_HMC_ID;
  bool ok = i2c_write_reg(QMC5883L_ADDR, REG_SET_RESET, 0x01);
  ok = ok && i2c_write_reg(QMC5883L_ADDR, REG_CONTROL_1, 0x05);  // OSR 512, 2 G, 50 Hz, cont.
  return ok ? flags : (uint8_t)(flags | FLAG_HMC_NACK);
}

bool qmc5883l_read(int16_t out3[3]) {
  uint8_t b[7];
  if (!i2c_read_regs(QMC5883L_ADDR, REG_DATA_X_L, b, 7)) return false;
  const uint8_t ovl = (b[REG_STATUS] & STATUS_OVL) ? 1 : 0;
  for (uint8_t i = 0; i < 3; i++)
    out3[i] = qmc_to_hmc((int16_t)(((uint16_t)b[2 * i + 1] << 8) | b[2 * i]), ovl);
  return true;
}
#endif
