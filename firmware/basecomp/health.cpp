#include "size_opt.h"  // first: the size options (size_opt.h)
#include "health.h"

#include "config.h"

void frozen_init(FrozenDetector* d, uint8_t n_words) {
  d->n_words = n_words > 6 ? 6 : n_words;
  d->repeats = 0;
  d->primed = 0;
}

uint8_t frozen_update(FrozenDetector* d, const int16_t* words) {
  uint8_t same = d->primed;
  for (uint8_t i = 0; i < d->n_words; i++) {
    if (words[i] != d->last[i]) same = 0;
    d->last[i] = words[i];
  }
  d->primed = 1;
  if (same) {
    if (d->repeats < 255) d->repeats++;
  } else {
    d->repeats = 0;
  }
  // FROZEN_READS identical reads = FROZEN_READS - 1 repeats of the first one
  return d->repeats >= FROZEN_READS - 1 ? 1 : 0;
}

uint8_t hmc_overflow(const int16_t* m) {
  return (m[0] == HMC_OVERFLOW_COUNT || m[1] == HMC_OVERFLOW_COUNT || m[2] == HMC_OVERFLOW_COUNT)
             ? 1
             : 0;
}

uint8_t mpu_saturated(const int16_t* w) {
  uint32_t norm2 = 0;
  for (uint8_t i = 0; i < 6; i++) {
    if (w[i] == -32768 || w[i] == 32767) return 1;
    if (i < 3) norm2 += (uint32_t)((int32_t)w[i] * w[i]);  // <= 3 * 32767^2 < 2^32
  }
  return norm2 < (uint32_t)(ACC_NORM_MIN_COUNTS * ACC_NORM_MIN_COUNTS) ? 1 : 0;
}
