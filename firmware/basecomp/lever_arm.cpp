#include "size_opt.h"  // first: the size options (size_opt.h)
#include "lever_arm.h"

#include "qfilter.h"  // qf_cross

void lever_init(LeverArm* l) {
  for (uint8_t i = 0; i < 3; i++) l->w_lp[i] = 0.0f;
  l->have = 0;
}

// alpha x r + w x (w x r), with the onboard filter's cross product (qfilter.h: one copy of it
// in the sketch, flash)
__attribute__((noinline)) void lever_compensate(LeverArm* l, const float r[3], const float w[3],
                                                float dt, float a[3], float* alpha) {
  if (r[0] == 0.0f && r[1] == 0.0f && r[2] == 0.0f) return;
  // w_lp += k (w - w_lp), k = dt / (tau + dt); alpha = (w - w_lp) / tau
  const float k = dt > 0.0f ? dt / (LEVER_TAU_ALPHA + dt) : 0.0f;
  float al[3], t[3], c[3];
  for (uint8_t i = 0; i < 3; i++) {
    if (!l->have) l->w_lp[i] = w[i];
    l->w_lp[i] += k * (w[i] - l->w_lp[i]);
    al[i] = (w[i] - l->w_lp[i]) * (1.0f / LEVER_TAU_ALPHA);
    if (alpha) alpha[i] = al[i];
  }
  l->have = 1;
  qf_cross(w, r, t);   // w x r
  qf_cross(w, t, c);   // w x (w x r)
  qf_cross(al, r, t);  // alpha x r
  for (uint8_t i = 0; i < 3; i++) a[i] -= (t[i] + c[i]) * (1.0f / LEVER_G0);
}
