// Sensor health checks (pure): "frozen" = the same words for FROZEN_READS consecutive reads,
// magnetometer ADC overflow = any axis at -4096. See PROTOCOL.md "Flags".
#ifndef BASECOMP_HEALTH_H
#define BASECOMP_HEALTH_H

#include <stdint.h>

struct FrozenDetector {
  int16_t last[6];
  uint8_t n_words;
  uint8_t repeats;  // consecutive reads equal to the previous one (saturates)
  uint8_t primed;
};

void frozen_init(FrozenDetector* d, uint8_t n_words);
// Feed one read; returns 1 when the sensor counts as frozen after this read.
uint8_t frozen_update(FrozenDetector* d, const int16_t* words);
// 1 when any of the three magnetometer words is the overflow value -4096.
uint8_t hmc_overflow(const int16_t* mag3);
// (v3) 1 when an MPU6050 reading (ax ay az gx gy gz) is saturated or impossible: a word at
// full scale (-32768 or 32767), or an accelerometer norm below 0.2 g (PROTOCOL.md "SATURATED").
uint8_t mpu_saturated(const int16_t* w6);

#endif
