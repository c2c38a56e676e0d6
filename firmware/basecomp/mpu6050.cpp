#include "size_opt.h"  // first: the size options (size_opt.h)
#include "mpu6050.h"

#include <avr/pgmspace.h>

#include "config.h"
#include "hw_facts.h"
#include "i2c_regs.h"

enum {
  REG_SMPLRT_DIV = 0x19,
  REG_CONFIG = 0x1A,
  REG_GYRO_CONFIG = 0x1B,
  REG_ACCEL_CONFIG = 0x1C,
  REG_INT_PIN_CFG = 0x37,
  REG_ACCEL_XOUT_H = 0x3B,
  REG_USER_CTRL = 0x6A,
  REG_PWR_MGMT_1 = 0x6B,
  REG_WHO_AM_I = 0x75
};

// The set-up writes, in order (register, value); a table in flash (one call site, not six)
static const uint8_t INIT_WRITES[][2] PROGMEM = {
    {REG_PWR_MGMT_1, 0x01},  // wake, clock = PLL gyro X
    {REG_SMPLRT_DIV, 0x00},
    {REG_CONFIG, 0x00},
    // full scale (firmware/hardware.json "mpu6050"): FS_SEL 3 = +-2000 deg/s, AFS_SEL 2 = +-8 g
    {REG_GYRO_CONFIG, HW_MPU6050_FS_SEL << 3},
    {REG_ACCEL_CONFIG, HW_MPU6050_AFS_SEL << 3},
    {REG_USER_CTRL, 0x00},    // aux I2C master off
    {REG_INT_PIN_CFG, 0x02},  // bypass on
};

uint8_t mpu6050_init(void) {
  uint8_t id = 0;
  if (!i2c_read_regs(MPU6050_ADDR, REG_WHO_AM_I, &id, 1)) return FLAG_MPU_NACK;
  // WHO_AM_I bits 6..1 hold 0x34 (0x68 >> 1), as I2Cdev's testConnection() checks
  const uint8_t flags = ((id >> 1) & 0x3F) == 0x34 ? 0 : FLAG_MPU_ID;
  bool ok = true;
  for (const uint8_t* w = INIT_WRITES[0]; ok && w < INIT_WRITES[0] + sizeof INIT_WRITES; w += 2)
    ok = i2c_write_reg(MPU6050_ADDR, pgm_read_byte(w), pgm_read_byte(w + 1));
  return ok ? flags : (uint8_t)(flags | FLAG_MPU_NACK);
}

bool mpu6050_read(int16_t out6[6]) {
  uint8_t b[14];
  if (!i2c_read_regs(MPU6050_ADDR, REG_ACCEL_XOUT_H, b, 14)) return false;
  for (uint8_t i = 0; i < 3; i++) {
    out6[i] = (int16_t)(((uint16_t)b[2 * i] << 8) | b[2 * i + 1]);          // accel
    out6[3 + i] = (int16_t)(((uint16_t)b[8 + 2 * i] << 8) | b[9 + 2 * i]);  // gyro
  }
  return true;
}
