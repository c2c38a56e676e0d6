#include "size_opt.h"  // first: the size options (size_opt.h)
#include "ik_closed.h"

#include <math.h>

// Written for code size on the AVR (every float operation is a library call there): one
// plane-rotation helper, one candidate loop shared by the reachable and the clipped pass.

static const float IK_PI = 3.14159265358979f;
static const float IK_HALF_PI = 1.57079632679490f;
static const float IK_TWO_PI = 6.28318530717959f;

void ik_limits_default(IkLimits* lim) {
  for (uint8_t i = 0; i < 3; i++) {
    lim->lo[i] = -IK_HALF_PI;
    lim->hi[i] = IK_HALF_PI;
  }
}

void ik_target(IkTarget* t, float yaw_d, float pitch_d) {
  t->yaw = yaw_d;
  t->pitch = pitch_d;
  const float cp = cosf(pitch_d);
  t->d[0] = cosf(yaw_d) * cp;
  t->d[1] = sinf(yaw_d) * cp;
  t->d[2] = -sinf(pitch_d);
}

static float __attribute__((noinline)) clampf(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

// (p, q) <- (c p + s q, -s p + c q): a plane rotation by -atan2(s, c)
static void __attribute__((noinline)) rot2(float c, float s, float* p, float* q) {
  const float a = *p, b = *q;
  *p = c * a + s * b;
  *q = c * b - s * a;
}

// squared distance between two joint vectors (the continuity cost of the library)
static float __attribute__((noinline)) dist2(const float a[3], const float b[3]) {
  float d = 0.0f;
  for (uint8_t i = 0; i < 3; i++) {
    const float e = a[i] - b[i];
    d += e * e;
  }
  return d;
}

// theta2 + theta3 = t23 with both inside their limits, theta2 as close to theta3 as possible
// (thesis_lib.arm.ik._split); returns 0 when no split exists.
static uint8_t split23(float t23, const IkLimits* lim, float* t2, float* t3) {
  float a = t23 - lim->hi[2], b = t23 - lim->lo[2];
  if (a < lim->lo[1]) a = lim->lo[1];
  if (b > lim->hi[1]) b = lim->hi[1];
  if (a > b + IK_LIMIT_SLACK) return 0;
  *t2 = clampf(0.5f * t23, a, b);
  *t3 = clampf(t23 - *t2, lim->lo[2], lim->hi[2]);
  return 1;
}

uint8_t ik_solve(const IkTarget* t, float roll, float pitch, float yaw, const float* theta0,
                 const IkLimits* lim, float theta[3]) {
  // cos / sin of yaw (alpha), pitch (beta), roll (gamma): R_b = Rz(alpha) Ry(beta) Rx(gamma)
  const float ang[3] = {yaw, pitch, roll};
  float c[3], s[3];
  for (uint8_t i = 0; i < 3; i++) {
    c[i] = cosf(ang[i]);
    s[i] = sinf(ang[i]);
  }
  // u = R^T d = Rx^T Ry^T Rz^T d
  float ux = t->d[0], uy = t->d[1], uz = t->d[2];
  rot2(c[0], s[0], &ux, &uy);
  rot2(c[1], -s[1], &ux, &uz);
  rot2(c[2], s[2], &uy, &uz);
  const float h = sqrtf(ux * ux + uy * uy);

  float b1[2], b23[2];
  uint8_t nb, flags = 0;
  if (h < IK_VERTICAL_TOL) {  // along z0: theta1 is free, keep theta0's (or 0)
    nb = 1;
    b1[0] = clampf(theta0 ? theta0[0] : 0.0f, lim->lo[0], lim->hi[0]);
    b23[0] = copysignf(IK_HALF_PI, uz);
    flags = IK_VERTICAL;
  } else {
    nb = 2;
    b1[0] = atan2f(uy, ux);
    b23[0] = atan2f(uz, h);
    // atan2(-uy, -ux) and atan2(uz, -h) without two more atan2 calls (signed zeros as atan2)
    b1[1] = b1[0] - copysignf(IK_PI, b1[0]);
    b23[1] = copysignf(IK_PI, uz) - b23[0];
  }

  // pass 0: candidates inside the limits (nearest theta0 wins, or the first without theta0);
  // pass 1 (none found): every candidate clipped to the limits, the one pointing closest.
  float best = 0.0f, ref[3] = {0.0f, 0.0f, 0.0f};
  if (theta0)
    for (uint8_t i = 0; i < 3; i++) ref[i] = theta0[i];
  const float lo1 = lim->lo[0] - IK_LIMIT_SLACK, hi1 = lim->hi[0] + IK_LIMIT_SLACK;
  // every branch's theta1 is in [-pi, pi]: its +-2 pi copies can only fit limits reaching past
  // +-pi, so with narrower ones (the servos') they are not tried (the same choice, fewer cycles)
  const uint8_t ncand = (lo1 > -IK_PI && hi1 < IK_PI) ? 1 : 3;
  for (uint8_t pass = 0; pass < 2; pass++) {
    uint8_t found = 0, costed = pass;  // pass 0 needs the cost only once there is a competitor
    for (uint8_t b = 0; b < nb; b++) {
      float t23 = b23[b], s2, s3;
      if (pass) t23 = clampf(t23, lim->lo[1] + lim->lo[2], lim->hi[1] + lim->hi[2]);
      if (!split23(t23, lim, &s2, &s3)) {
        if (!pass) continue;
        s2 = clampf(0.5f * t23, lim->lo[1], lim->hi[1]);  // a clipped sum always splits
        s3 = clampf(t23 - s2, lim->lo[2], lim->hi[2]);
      }
      float c1 = b1[b];
      for (uint8_t k = 0; k < (pass ? 3 : ncand); k++) {  // theta1, theta1 - 2 pi, theta1 + 2 pi (the library's order)
        if (k == 1) c1 -= IK_TWO_PI;
        else if (k == 2) c1 += 2.0f * IK_TWO_PI;
        float cost = 0.0f;
        if (!pass) {
          if (!(c1 >= lo1 && c1 <= hi1)) continue;
          if (found) {  // a second candidate (e.g. near theta1 = +-90 deg): compare distances
            if (!costed) best = dist2(theta, ref);
            costed = 1;
            const float cand[3] = {c1, s2, s3};
            cost = dist2(cand, ref);
          }
        } else {  // forward pointing of the clipped candidate: d = Rz Ry Rx u (Eq 2.7)
          const float t1 = clampf(c1, lim->lo[0], lim->hi[0]), t23c = s2 + s3;
          const float c23 = cosf(t23c);
          float dx = c23 * cosf(t1), dy = c23 * sinf(t1), dz = sinf(t23c);
          rot2(c[2], -s[2], &dy, &dz);
          rot2(c[1], s[1], &dx, &dz);
          rot2(c[0], -s[0], &dx, &dy);
          float ey = t->yaw - atan2f(dy, dx);
          ey -= IK_TWO_PI * floorf(ey / IK_TWO_PI + 0.5f);  // wrapped to [-pi, pi)
          const float ep = t->pitch - atan2f(-dz, sqrtf(dx * dx + dy * dy));
          cost = ey * ey + ep * ep;
        }
        if (!found || cost < best) {
          found = 1;
          best = cost;  // (pass 0, first candidate: not yet costed, overwritten when needed)
          theta[0] = c1;  // clipped below (the slack of pass 0, the clip of pass 1)
          theta[1] = s2;
          theta[2] = s3;
          if (!pass && !theta0) break;  // the library's rule without theta0: the first
        }
      }
      if (found && !pass && !theta0) break;
    }
    if (found) {
      theta[0] = clampf(theta[0], lim->lo[0], lim->hi[0]);
      return (uint8_t)(flags | (pass ? IK_UNREACHABLE : 0));
    }
  }
  return flags;  // not reached: pass 1 always finds a candidate
}
