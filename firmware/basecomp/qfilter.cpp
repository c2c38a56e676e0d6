#include "qfilter.h"

#include <math.h>
#include <string.h>

#ifdef QF_RUNTIME_PARAMS
#define P_(name, field) (p->field)
#else
#define P_(name, field) (QF_DEFAULT_##name)
#endif

// Written for flash size on the AVR (every float operation is a library call there): one
// copy of each vector operation, the corrections of both sensors applied as one rotation.

static float sq3(const float v[3]) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; }

// out = a * b (Hamilton product): out[i] = sum_j +-a[j] b[i ^ j], the minus signs in QNEG
// (bit 4 i + j); a loop rather than 16 unrolled products, for flash size
static const uint16_t QNEG = 0x0E | (0x8 << 4) | (0x2 << 8) | (0x4 << 12);
static void qmul(const float a[4], const float b[4], float out[4]) {
  for (uint8_t i = 0; i < 4; i++) {
    float acc = 0.0f;
    for (uint8_t j = 0; j < 4; j++) {
      const float p = a[j] * b[i ^ j];
      acc = ((QNEG >> (4 * i + j)) & 1) ? acc - p : acc + p;
    }
    out[i] = acc;
  }
}

static void cross(const float a[3], const float b[3], float out[3]) {
  for (uint8_t i = 0; i < 3; i++) {
    const uint8_t j = i == 2 ? 0 : i + 1, k = j == 2 ? 0 : j + 1;
    out[i] = a[j] * b[k] - a[k] * b[j];
  }
}

// out = q v q* (sensor -> earth): t = 2 u x v, out = v + w t + u x t
static void qrot(const float q[4], const float v[3], float out[3]) {
  float t[3], c[3];
  cross(q + 1, v, t);
  for (uint8_t i = 0; i < 3; i++) t[i] *= 2.0f;
  cross(q + 1, t, c);
  for (uint8_t i = 0; i < 3; i++) out[i] = v[i] + q[0] * t[i] + c[i];
}

void qf_init(QFilter* f) {
  memset(f, 0, sizeof(*f));  // every float 0.0f (all bits zero), counters 0; for flash size
  f->q[0] = 1.0f;
  f->lp[2] = 1.0f;
}

// y += k (x - y) for 3-vectors. One copy for all low-passes: flash
__attribute__((noinline)) static void lowpass3(float y[3], const float x[3], float k) {
  for (uint8_t i = 0; i < 3; i++) y[i] += k * (x[i] - y[i]);
}

// dt / tau = dt * inv_tau, at most 1. The callers pass 1 / tau: in the firmware build tau is a
// constant, so 1 / tau folds at compile time (inside this noinline function it was a float
// division, ~480 AVR cycles, on every call); the host build divides at the call, as before.
__attribute__((noinline)) static float gain(float dt, float inv_tau) {
  const float k = dt * inv_tau;
  return k > 1.0f ? 1.0f : k;
}

// atan2(y, x) to within 1e-5 rad for the heading error (Abramowitz & Stegun 4.4.47 on
// [0, 1], octant reduction), at about half the cycles of avr-libc's atan2f
static float atan2_approx(float y, float x) {
  const float ax = x < 0.0f ? -x : x, ay = y < 0.0f ? -y : y;
  const float mx = ax > ay ? ax : ay;
  if (!(mx > 0.0f)) return 0.0f;
  const float z = (ax > ay ? ay : ax) / mx;
  const float z2 = z * z;
  float r = z * (0.9998660f + z2 * (-0.3302995f + z2 * (0.1801410f + z2 * (-0.0851330f +
                                                                         z2 * 0.0208351f))));
  if (ay > ax) r = 1.57079632679490f - r;
  if (x < 0.0f) r = 3.14159265358979f - r;
  return y < 0.0f ? -r : r;
}

void qf_update(QFilter* f, const float g[3], const float a[3], const float m[3], uint8_t mag_ok,
               float dt QF_PARAMS_ARG) {
  const float an = sqrtf(sq3(a));
  f->flags = 0;
  if (!(an > 0.0f)) return;  // no accelerometer direction (all zero or NaN): hold
  const uint8_t starting = f->init < QF_INIT_STEPS;
  if (starting) f->init++;

  // 1. gyro: q <- q * exp(w dt / 2), w = g - b; cos and sin(x)/x by their series to x^4
  // (error < 1e-6 for a half-angle x < 0.27 rad, i.e. 1500 deg/s at 50 Hz)
  float w[3];
  for (uint8_t i = 0; i < 3; i++) w[i] = g[i] - f->b[i];
  const float w2 = sq3(w);
  const float h = 0.5f * dt;
  const float x2 = h * h * w2;
  const float s = h * (1.0f - x2 * ((1.0f / 6.0f) - x2 * (1.0f / 120.0f)));
  const float dq[4] = {1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f)), s * w[0], s * w[1], s * w[2]};
  float t[4];
  qmul(f->q, dq, t);
  for (uint8_t i = 0; i < 4; i++) f->q[i] = t[i];

  // 2. rest: gyro and accelerometer both steady (within rest_gyr, rest_acc of the samples at
  // which the steady spell began: whatever the bias, and a slow turn moves the accelerometer
  // away), |a| within rest_acc of 1 g and |w - b| < QF_REST_MAX_RATE, for tau_rest s -> the bias
  // follows the gyro (learned at rest only)
  const float dev = an - 1.0f;
  const float rg = P_(REST_GYR, rest_gyr), ra = P_(REST_ACC, rest_acc);
  float dg2 = 0.0f, da2 = 0.0f;
  for (uint8_t i = 0; i < 3; i++) {
    const float dg = g[i] - f->g_ref[i], da = a[i] - f->a_ref[i];
    dg2 += dg * dg;
    da2 += da * da;
  }
  if (dg2 < rg * rg && da2 < ra * ra && w2 < QF_REST_MAX_RATE * QF_REST_MAX_RATE && dev < ra &&
      dev > -ra) {
    f->t_rest += dt;
  } else {  // not steady: a new spell may begin here
    f->t_rest = 0.0f;
    for (uint8_t i = 0; i < 3; i++) {
      f->g_ref[i] = g[i];
      f->a_ref[i] = a[i];
    }
  }
  const float tau_rest = P_(TAU_REST, tau_rest);
  if (f->t_rest >= tau_rest) {
    const float k = gain(dt, 1.0f / tau_rest);
    lowpass3(f->b, g, k);
    f->flags |= QF_FLAG_REST;
  }
  // at rest the accelerometer is gravity: tilt and heading corrected QF_REST_SPEEDUP x faster
  const float dtc = (f->flags & QF_FLAG_REST) ? dt * QF_REST_SPEEDUP : dt;

  // 3. accelerometer: every sample into the earth-frame low-pass (a gate on |a| would bias its
  // mean); the tilt correction turns the earth frame about a horizontal axis towards it, with
  // the gain divided by 1 + motion / acc_gate (motion: ||a| - 1| low-passed over tau_lp)
  float v[3];
  qrot(f->q, a, v);
  const float kl = starting ? 1.0f : gain(dt, 1.0f / P_(TAU_LP, tau_lp));
  lowpass3(f->lp, v, kl);  // vectors, not directions
  f->motion += kl * ((dev < 0.0f ? -dev : dev) - f->motion);
  f->flags |= QF_FLAG_ACC_USED;
  const float ln = sqrtf(sq3(f->lp));
  const float gate = P_(ACC_GATE, acc_gate);
  const float ka = (starting ? 1.0f : gain(dtc, 1.0f / P_(TAU_ACC, tau_acc))) * gate /
                   ((gate + f->motion + QF_EPS) * ln);  // acc_gate = 0: gyro only
  float e[3] = {ka * f->lp[1], -ka * f->lp[0], 0.0f};  // k (lp x z) / |lp|

  // 4. magnetometer: heading error = angle of the horizontal earth-frame field from north
  // (+y); corrected about earth z only, when norm and sin(dip) match the reference
  if (mag_ok) {
    qrot(f->q, m, v);
    const float n2 = sq3(m);
    if (n2 > 0.0f && v[0] * v[0] + v[1] * v[1] > QF_MAG_MIN_HORIZ2 * n2) {  // field not near vertical
      const float norm = sqrtf(n2);
      // sin(dip) against the low-passed vertical lp, not the estimate's z: a tilt error (an
      // unseen step, start-up) turns q m and lp alike, so it does not reject the field
      const float dip = (v[0] * f->lp[0] + v[1] * f->lp[1] + v[2] * f->lp[2]) / (norm * ln);
      if (starting || !(f->m_norm > 0.0f)) {  // start-up or first field: the reference
        f->m_norm = norm;
        f->m_dip = dip;
      }
      const float dn = norm - f->m_norm, dd = dip - f->m_dip;
      const float tol = P_(MAG_NORM, mag_norm) * f->m_norm;
      const float dtol = P_(MAG_DIP, mag_dip);
      const float t_new = P_(T_NEWREF, t_newref);
      if (dn < tol && dn > -tol && dd < dtol && dd > -dtol) {
        e[2] = -(starting ? 1.0f : gain(dtc, 1.0f / P_(TAU_MAG, tau_mag))) * atan2_approx(-v[0], v[1]);
        const float kr = gain(dt, 1.0f / t_new);  // the reference follows slow changes
        f->m_norm += kr * dn;
        f->m_dip += kr * dd;
        f->t_rej = 0.0f;
        f->flags |= QF_FLAG_MAG_USED;
      } else {
        f->t_rej += dt;
        f->flags |= QF_FLAG_MAG_REJECTED;
        if (f->t_rej >= t_new) {  // a lasting change of the field: adopt it
          f->m_norm = norm;
          f->m_dip = dip;
          f->t_rej = 0.0f;
        }
      }
    }
  }

  // 5. both corrections as one small earth-frame rotation r = [1, e/2]: q <- r q, and the
  // stored low-pass turned with it (first order: lp += e x lp) so it stays in the same frame
  // r q = [w - (e . u) / 2, u + (w e + e x u) / 2] for q = [w, u]
  float c[3];
  cross(e, f->q + 1, c);
  t[0] = f->q[0];
  for (uint8_t i = 0; i < 3; i++) {
    t[0] -= 0.5f * e[i] * f->q[i + 1];
    t[i + 1] = f->q[i + 1] + 0.5f * (f->q[0] * e[i] + c[i]);
  }
  // renormalise: q was a unit quaternion and the step is small, so |t|^2 = 1 + d with tiny d
  // and one Newton step from 1, 1 / sqrt(1 + d) ~ 1 - d / 2, is exact to 3/8 d^2 (< 4e-9 for
  // |d| < 1e-4: below float resolution); larger steps (start-up) take the exact root
  float n = 0.0f;
  for (uint8_t i = 0; i < 4; i++) n += t[i] * t[i];
  const float dn = n - 1.0f;
  n = (dn < QF_RENORM_TOL && dn > -QF_RENORM_TOL) ? 1.0f - 0.5f * dn : 1.0f / sqrtf(n);
  for (uint8_t i = 0; i < 4; i++) f->q[i] = t[i] * n;
  cross(e, f->lp, c);
  for (uint8_t i = 0; i < 3; i++) f->lp[i] += c[i];
}

void qf_euler(const QFilter* f, float* roll, float* pitch, float* yaw) {
  const float w = f->q[0], x = f->q[1], y = f->q[2], z = f->q[3];
  *roll = atan2f(2.0f * (w * x + y * z), 1.0f - 2.0f * (x * x + y * y));
  const float sp = 2.0f * (w * y - z * x);
  const float cp2 = 1.0f - sp * sp;
  *pitch = atan2f(sp, cp2 > 0.0f ? sqrtf(cp2) : 0.0f);
  *yaw = atan2f(2.0f * (w * z + x * y), 1.0f - 2.0f * (y * y + z * z));
}

#ifdef QF_RUNTIME_PARAMS
extern "C" int qf_sizeof_state(void) { return (int)sizeof(QFilter); }

extern "C" int qf_run(const QfParams* p, int n, const double* gyr, const double* acc,
                      const double* mag, double dt, const double* dts, double* quat_out,
                      double* bias_out, uint8_t* flags_out) {
  if (!p || !gyr || !acc || !quat_out || n < 0) return -1;
  QFilter f;
  qf_init(&f);
  for (int k = 0; k < n; k++) {
    float g[3], a[3], m[3];
    for (int i = 0; i < 3; i++) {
      g[i] = (float)gyr[3 * k + i];
      a[i] = (float)acc[3 * k + i];
      m[i] = mag ? (float)mag[3 * k + i] : 0.0f;
    }
    qf_update(&f, g, a, m, mag ? 1 : 0, dts ? (float)dts[k] : (float)dt, p);
    for (int i = 0; i < 4; i++) quat_out[4 * k + i] = (double)f.q[i];
    if (bias_out)
      for (int i = 0; i < 3; i++) bias_out[3 * k + i] = (double)f.b[i];
    if (flags_out) flags_out[k] = f.flags;
  }
  return 0;
}
#endif

// (issue 19) gyrocompass heading (qfilter.h): q <- r q with r = [cos h, 0, 0, sin h] about the
// earth's z, h = k e / 2, e the yaw error wrapped to (-pi, pi]. The earth-frame low-pass lp is
// not turned with the frame: its horizontal part is ~0 once the tilt has converged (flash).
__attribute__((noinline)) void qf_heading(QFilter* f, float yaw, float dt) {
  float roll, pitch, now;
  qf_euler(f, &roll, &pitch, &now);
  float e = yaw - now;
  if (e > 3.14159265358979f) e -= 2.0f * 3.14159265358979f;
  else if (e <= -3.14159265358979f) e += 2.0f * 3.14159265358979f;
  float k = dt * (1.0f / QF_TAU_HDT);
  if (!(k < 1.0f) || f->init < QF_INIT_STEPS) k = 1.0f;
  const float h = 0.5f * k * e, c = cosf(h), s = sinf(h);
  float t[4];
  for (uint8_t i = 0; i < 4; i++) t[i] = f->q[i];
  // r q: w' = c w - s z, x' = c x - s y, y' = c y + s x, z' = c z + s w
  for (uint8_t i = 0; i < 4; i++) f->q[i] = c * t[i] + (i == 1 || i == 0 ? -s : s) * t[3 - i];
}

#ifdef QF_RUNTIME_PARAMS
// Host library (ctypes): one qf_heading on the state (q[4], lp[3], init steps), in place.
extern "C" int qf_heading_state(double* q, double* lp, int init, double yaw, double dt) {
  if (!q || !lp) return -1;
  QFilter f;
  qf_init(&f);
  for (int i = 0; i < 4; i++) f.q[i] = (float)q[i];
  for (int i = 0; i < 3; i++) f.lp[i] = (float)lp[i];
  f.init = (uint8_t)(init < QF_INIT_STEPS ? init : QF_INIT_STEPS);
  qf_heading(&f, (float)yaw, (float)dt);
  for (int i = 0; i < 4; i++) q[i] = (double)f.q[i];
  for (int i = 0; i < 3; i++) lp[i] = (double)f.lp[i];
  return 0;
}
#endif
