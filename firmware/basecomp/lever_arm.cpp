#include "size_opt.h"  // first: the size options (size_opt.h)
#include "lever_arm.h"

void lever_init(LeverArm* l) {
  for (uint8_t i = 0; i < 3; i++) l->w_lp[i] = 0.0f;
  l->have = 0;
}

// alpha x r + w x (w x r) = M r with M = [alpha]x + w w^T - |w|^2 I, one element of M at a time
// (flash: every float operation is a library call on the AVR, so each is written once)
__attribute__((noinline)) void lever_compensate(LeverArm* l, const float r[3], const float w[3],
                                                float dt, float a[3], float* alpha) {
  if (r[0] == 0.0f && r[1] == 0.0f && r[2] == 0.0f) return;
  // w_lp += k (w - w_lp), k = dt / (tau + dt); alpha = (w - w_lp) / tau
  const float k = dt > 0.0f ? dt / (LEVER_TAU_ALPHA + dt) : 0.0f;
  float ww = 0.0f, al[3];
  for (uint8_t i = 0; i < 3; i++) {
    if (!l->have) l->w_lp[i] = w[i];
    l->w_lp[i] += k * (w[i] - l->w_lp[i]);
    al[i] = (w[i] - l->w_lp[i]) * (1.0f / LEVER_TAU_ALPHA);
    if (alpha) alpha[i] = al[i];
    ww += w[i] * w[i];
  }
  l->have = 1;
  for (uint8_t i = 0; i < 3; i++) {
    float t = 0.0f;
    for (uint8_t j = 0; j < 3; j++) {
      float m = w[i] * w[j];
      if (i == j) {
        m -= ww;
      } else {  // [alpha]x: +alpha_k when j follows i by two (k the third index), else -alpha_k
        const float ak = al[3 - i - j];
        m = (j == (i + 2) % 3) ? m + ak : m - ak;
      }
      t += m * r[j];
    }
    a[i] -= t * (1.0f / LEVER_G0);
  }
}
