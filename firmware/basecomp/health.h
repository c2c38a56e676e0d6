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

#endif
