#include "size_opt.h"  // first: the size options (size_opt.h)
#include "magnetometer.h"

#include "config.h"

const char* mag_name(uint8_t chip) {
  return chip == MAG_HMC5883L ? "hmc5883l" : chip == MAG_QMC5883L ? "qmc5883l" : "none";
}

#ifdef __AVR__
#include "hmc5883l.h"
#include "qmc5883l.h"

uint8_t mag_init(uint8_t* chip) {
  uint8_t f = hmc5883l_init();
  if (!(f & FLAG_HMC_NACK) || !qmc5883l_probe()) {
    // an HMC5883L (or nothing at either address: the thesis's "failed" case)
    *chip = (f & FLAG_HMC_NACK) ? MAG_NONE : MAG_HMC5883L;
    return f;
  }
  f = qmc5883l_init();
  *chip = MAG_QMC5883L;
  return f;
}

bool mag_read(uint8_t chip, int16_t out3[3]) {
  if (chip == MAG_QMC5883L) return qmc5883l_read(out3);
  return hmc5883l_read(out3);
}
#endif
