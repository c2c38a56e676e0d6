#include "size_opt.h"  // first: the size options (size_opt.h)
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

// a . b (sq3: |v|^2); one copy: flash
__attribute__((noinline)) static float dot3(const float a[3], const float b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static float sq3(const float v[3]) { return dot3(v, v); }

// out = a * b (Hamilton product): out[i] = sum_j +-a[j] b[i ^ j], the minus signs in QNEG
// (bit 4 i + j); a loop rather than 16 unrolled products, for flash size
static const uint16_t QNEG = 0x0E | (0x8 << 4) | (0x2 << 8) | (0x4 << 12);
static void qmul(const float a[4], const float b[4], float out[4]) {
  for (uint8_t i = 0; i < 4; i++) {
    float acc = a[0] * b[i];  // j = 0: always +
    for (uint8_t j = 1; j < 4; j++) {
      const float p = a[j] * b[i ^ j];
      acc = ((QNEG >> (4 * i + j)) & 1) ? acc - p : acc + p;
    }
    out[i] = acc;
  }
}

// (also the lever arm's, lever_arm.cpp: one copy, flash)
__attribute__((noinline)) void qf_cross(const float a[3], const float b[3], float out[3]) {
  for (uint8_t i = 0; i < 3; i++) {
    const uint8_t j = i == 2 ? 0 : i + 1, k = j == 2 ? 0 : j + 1;
    out[i] = a[j] * b[k] - a[k] * b[j];
  }
}

// out = q v q* for q = [w, u] (sensor -> earth): t = 2 u x v, out = v + w t + u x t. With -w,
// i.e. the quaternion -q* (the same rotation as q*): out = q* v q (earth -> sensor)
static void qrot(const float u[3], float w, const float v[3], float out[3]) {
  float t[3], c[3];
  qf_cross(u, v, t);
  for (uint8_t i = 0; i < 3; i++) t[i] *= 2.0f;
  qf_cross(u, t, c);
  for (uint8_t i = 0; i < 3; i++) out[i] = v[i] + w * t[i] + c[i];
}

void qf_init(QFilter* f) {
  memset(f, 0, sizeof(*f));  // every float 0.0f (all bits zero), counters 0; for flash size
  f->q[0] = 1.0f;
  f->lp[2] = 1.0f;
}

// y += k x for 3-vectors (both bias updates). One copy: flash
__attribute__((noinline)) static void axpy3(float y[3], const float x[3], float k) {
  for (uint8_t i = 0; i < 3; i++) y[i] += k * x[i];
}

// y += k (x - y) for 3-vectors. One copy for all low-passes: flash
__attribute__((noinline)) static void lowpass3(float y[3], const float x[3], float k) {
  for (uint8_t i = 0; i < 3; i++) y[i] += k * (x[i] - y[i]);
}

// |x| < tol. One copy for all symmetric tests: flash
__attribute__((noinline)) static uint8_t within(float x, float tol) { return x < tol && x > -tol; }

// dt / tau = dt * inv_tau, at most 1 (the start-up steps take 1 instead). The callers pass
// 1 / tau: in the firmware build tau is a constant, so 1 / tau folds at compile time (inside
// this noinline function it was a float division, ~480 AVR cycles, on every call); the host
// build divides at the call, as before.
__attribute__((noinline)) static float gain(float dt, float inv_tau) {
  const float k = dt * inv_tau;
  return k > 1.0f ? 1.0f : k;
}

static const uint8_t INIT_RESTED = 0x80;  // QFilter.init's bit 7 (qf_update)

// atan2(y, x) / 2 to within 0.5e-5 rad for the heading error (Abramowitz & Stegun 4.4.47 on
// [0, 1], octant reduction; every constant halved, so every result is exactly half the full
// angle's), at about half the cycles of avr-libc's atan2f
static float atan2_half(float y, float x) {
  const float ax = fabsf(x), ay = fabsf(y);
  const uint8_t steep = ay > ax;  // reduce to z = min / max in [0, 1]; max > 0: the caller
  const float z = steep ? ax / ay : ay / ax;  // checked the horizontal field
  const float z2 = z * z;
  // z (c0 + z2 (c1 + z2 (c2 + z2 (c3 + z2 c4)))), Horner from c4: a loop, for flash
  static const float C[5] = {0.5f * 0.9998660f, 0.5f * -0.3302995f, 0.5f * 0.1801410f,
                             0.5f * -0.0851330f, 0.5f * 0.0208351f};
  float r = C[4];
  for (int8_t i = 3; i >= 0; i--) r = C[i] + z2 * r;
  r *= z;
  if (steep) r = 0.5f * 1.57079632679490f - r;
  if (x < 0.0f) r = 0.5f * 3.14159265358979f - r;
  return y < 0.0f ? -r : r;
}

// noinline: inlined into the loop, the sketch was 264 B larger
__attribute__((noinline)) void qf_update(QFilter* f, const float g[3], const float a[3],
                                         const float m[3], uint8_t mag_ok, float dt QF_PARAMS_ARG) {
  // (issue 19) sea mode (qfilter.h QF_SEA): no rest, the sea's time constants
  const uint8_t sea = mag_ok & QF_SEA;
  const float an = sqrtf(sq3(a));
  const uint8_t mag_flags = f->flags & (QF_FLAG_MAG_USED | QF_FLAG_MAG_REJECTED);
  f->flags = 0;
  if (!(an > 0.0f)) return;  // no accelerometer direction (all zero or NaN): hold
  // sea mode: after QF_SEA_T_SETTLE s at sea its three time constants are QF_SEA_SLOW x longer
  float ks = 1.0f;
  if (sea) {
    if (f->t_sea < QF_SEA_T_SETTLE) f->t_sea += dt;
    else ks = 1.0f / QF_SEA_SLOW;
  }
  // QFilter.init: bits 0-6 count the start-up steps (0 ... QF_INIT_STEPS - 1), then go round
  // QF_INIT_STEPS ... QF_INIT_STEPS + QF_BIAS_EVERY - 1; bit 7 (INIT_RESTED): a rest has
  // measured the bias. The bias work (section 5) runs once a round, the magnetometer's on the
  // other steps: the two never add up in one step (AVR cycles)
  uint8_t step = f->init & (INIT_RESTED - 1);
  const uint8_t starting = step < QF_INIT_STEPS;
  uint8_t bias_step = 0;
  if (++step == QF_INIT_STEPS + QF_BIAS_EVERY) {
    step = QF_INIT_STEPS;
    bias_step = 1;
  }
  f->init = (f->init & INIT_RESTED) | step;

  // 1. gyro: q <- q * exp(w dt / 2), w = g - b; cos and sin(x)/x by their series to x^4
  // (error < 1e-6 for a half-angle x < 0.27 rad, i.e. 1500 deg/s at 50 Hz)
  float w[3];
  for (uint8_t i = 0; i < 3; i++) w[i] = g[i] - f->b[i];
  const float w2 = sq3(w);
  const float h = 0.5f * dt;
  const float x2 = h * h * w2;
  const float s = h * (1.0f - x2 * ((1.0f / 6.0f) - x2 * (1.0f / 120.0f)));
  {  // (scoped: the stack slots serve section 6 again; the UNO's stack is short)
    const float dq[4] = {1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f)), s * w[0], s * w[1], s * w[2]};
    float t[4];
    qmul(f->q, dq, t);
    for (uint8_t i = 0; i < 4; i++) f->q[i] = t[i];
  }

  // 2. rest: gyro and accelerometer both steady (within rest_gyr, rest_acc of the samples at
  // which the steady spell began: whatever the bias, and a slow turn moves the accelerometer
  // away), |a| within rest_acc of 1 g and |w - b| < QF_REST_MAX_RATE, for tau_rest s. The
  // cheap tests first: in motion the spell's distances are not computed
  const float dev = an - 1.0f;
  const float rg = P_(REST_GYR, rest_gyr), ra = P_(REST_ACC, rest_acc);
  uint8_t steady = !sea && w2 < QF_REST_MAX_RATE * QF_REST_MAX_RATE && within(dev, ra);
  if (steady) {
    float dg2 = 0.0f, da2 = 0.0f;
    for (uint8_t i = 0; i < 3; i++) {
      const float dg = g[i] - f->g_ref[i], da = a[i] - f->a_ref[i];
      dg2 += dg * dg;
      da2 += da * da;
    }
    steady = dg2 < rg * rg && da2 < ra * ra;
  }
  if (steady) {
    f->t_rest += dt;
    for (uint8_t i = 0; i < 3; i++) f->g_sum[i] += w[i];  // g - b, b fixed between bias steps
  } else {  // not steady: a new spell may begin here
    f->t_rest = 0.0f;
    for (uint8_t i = 0; i < 3; i++) {
      f->g_ref[i] = g[i];
      f->a_ref[i] = a[i];
      f->g_sum[i] = 0.0f;
    }
  }
  const float tau_rest = P_(TAU_REST, tau_rest);
  const uint8_t rest = f->t_rest >= tau_rest;
  if (rest) f->flags |= QF_FLAG_REST;
  // at rest the accelerometer is gravity: tilt and heading corrected QF_REST_SPEEDUP x faster
  const float dtc = rest ? dt * QF_REST_SPEEDUP : dt;

  // 3. accelerometer: every sample into the earth-frame low-pass (a gate on |a| would bias its
  // mean); the tilt correction turns the earth frame about a horizontal axis towards it, with
  // the gain divided by 1 + motion / acc_gate (motion: ||a| - 1| low-passed over tau_lp)
  float v[3];
  qrot(f->q + 1, f->q[0], a, v);
  const float kl =
      starting ? 1.0f : gain(dt, sea ? ks * (1.0f / QF_SEA_TAU_LP) : 1.0f / P_(TAU_LP, tau_lp));
  lowpass3(f->lp, v, kl);  // vectors, not directions
  f->motion += kl * (fabsf(dev) - f->motion);
  f->flags |= QF_FLAG_ACC_USED;
  const float ln = sqrtf(sq3(f->lp));
  const float gate = P_(ACC_GATE, acc_gate);
  // eh = e / 2, half the correction's rotation vector e = k (lp x z) / |lp| (halving is exact
  // and saves the halving of section 6)
  const float kh = (starting ? 1.0f
                              : gain(dtc, sea ? ks * (1.0f / QF_SEA_TAU_ACC)
                                              : 1.0f / P_(TAU_ACC, tau_acc))) *
                   (0.5f * gate) / ((gate + f->motion + QF_EPS) * ln);  // acc_gate 0: gyro only
  float eh[3] = {kh * f->lp[1], -kh * f->lp[0], 0.0f};

  // 4. on bias steps, 5. the gyro bias (QF_BIAS_EVERY steps' worth at once); on the other
  // steps 4. the magnetometer.
  // 5. At rest the bias follows the mean of the gyro since the last bias step. In motion,
  // below QF_BIAS_MAX_RATE, it integrates the corrections (the integral term of a PI loop, as
  // Mahony's; VQF estimates the bias in motion too): a bias error db turns the estimate by
  // R db dt a step, which the corrections undo, e = -R db dt, so b -= (N / tau) R^T e learns db
  // with the time constant tau: QF_BIAS_TAU0 until a rest has measured the bias, tau_bias
  // after. e carries the motion gate of the tilt gain, and no heading part when the field is
  // rejected; the rate gate also bounds the bias learned (within QF_BIAS_MAX_RATE of g)
  if (bias_step) {
    // hold the last step's heading correction (the error moves slowly) and its verdict
    eh[2] = f->h_mag;
    f->flags |= mag_flags;
    if (mag_flags & QF_FLAG_MAG_REJECTED) f->t_rej += dt;
    if (rest) {  // the last QF_BIAS_EVERY gyro samples were all steady (tau_rest >= N dt)
      // b += k (mean of g - b): the bias follows the gyro's mean
      axpy3(f->b, f->g_sum, gain(QF_BIAS_EVERY * dt, 1.0f / tau_rest) * (1.0f / QF_BIAS_EVERY));
      f->init |= INIT_RESTED;  // a bias measured at rest: from now on learned slowly
    } else if (w2 < QF_BIAS_MAX_RATE * QF_BIAS_MAX_RATE) {
      qrot(f->q + 1, -f->q[0], eh, v);  // R^T e / 2
      // tau = QF_BIAS_TAU0 while the bias was never measured at rest (a ship that left port
      // powered up), then tau_bias
      // (each quotient a constant in the firmware; v is R^T e / 2)
      // (at sea QF_SEA_TAU_BIAS, whatever a rest measured before)
      axpy3(f->b, v, sea ? ks * (-2.0f * QF_BIAS_EVERY / QF_SEA_TAU_BIAS)
                         : (f->init & INIT_RESTED) ? -2.0f * QF_BIAS_EVERY / P_(TAU_BIAS, tau_bias)
                                                   : -2.0f * QF_BIAS_EVERY / QF_BIAS_TAU0);
    }
    memset(f->g_sum, 0, sizeof(f->g_sum));
  } else if (mag_ok == 1) {  // (QF_SEA: no magnetometer)
    // 4. magnetometer: heading error = angle of the horizontal earth-frame field from north
    // (+y); corrected about earth z only, when norm and sin(dip) match the reference
    qrot(f->q + 1, f->q[0], m, v);
    const float n2 = sq3(m);
    // field not near vertical (false for a zero or NaN field too)
    if (v[0] * v[0] + v[1] * v[1] > QF_MAG_MIN_HORIZ2 * n2) {
      const float norm = sqrtf(n2);
      // sin(dip) against the low-passed vertical lp, not the estimate's z: a tilt error (an
      // unseen step, start-up) turns q m and lp alike, so it does not reject the field
      const float dip = dot3(v, f->lp) / (norm * ln);
      if (starting || !(f->m_norm > 0.0f)) {  // start-up or first field: the reference
        f->m_norm = norm;
        f->m_dip = dip;
      }
      const float dn = norm - f->m_norm, dd = dip - f->m_dip;
      const float tol = P_(MAG_NORM, mag_norm) * f->m_norm;
      const float dtol = P_(MAG_DIP, mag_dip);
      const float t_new = P_(T_NEWREF, t_newref);
      if (within(dn, tol) && within(dd, dtol)) {
        eh[2] = -(starting ? 1.0f : gain(dtc, 1.0f / P_(TAU_MAG, tau_mag))) *
                atan2_half(-v[0], v[1]);
        const float kr = gain(dt, 1.0f / t_new);  // the reference follows slow changes (in
        // start-up dn = dd = 0: the reference was just set)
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


  f->h_mag = eh[2];  // held on the next bias step (0 unless the field was used)

  // 6. both corrections as one small earth-frame rotation r = [1, e/2]: q <- r q, and the
  // stored low-pass turned with it (first order: lp += e x lp) so it stays in the same frame
  // r q = [w - (e . u) / 2, u + (w e + e x u) / 2] for q = [w, u]
  float t[4], c[3];
  qf_cross(eh, f->q + 1, c);
  t[0] = f->q[0];
  for (uint8_t i = 0; i < 3; i++) {
    t[0] -= eh[i] * f->q[i + 1];
    t[i + 1] = f->q[i + 1] + (f->q[0] * eh[i] + c[i]);
  }
  // renormalise: q was a unit quaternion and the step is small, so |t|^2 = 1 + d with tiny d
  // and one Newton step from 1, 1 / sqrt(1 + d) ~ 1 - d / 2, is exact to 3/8 d^2 (< 4e-9 for
  // |d| < 1e-4: below float resolution); larger steps (start-up) take the exact root
  float n = 0.0f;
  for (uint8_t i = 0; i < 4; i++) n += t[i] * t[i];
  const float dn = n - 1.0f;
  n = within(dn, QF_RENORM_TOL) ? 1.0f - 0.5f * dn : 1.0f / sqrtf(n);
  for (uint8_t i = 0; i < 4; i++) f->q[i] = t[i] * n;
  qf_cross(eh, f->lp, c);
  for (uint8_t i = 0; i < 3; i++) f->lp[i] += c[i] + c[i];  // e x lp = 2 eh x lp
}

void qf_euler(const QFilter* f, float* roll, float* pitch, float* yaw) {
  const float w = f->q[0], x = f->q[1], y = f->q[2], z = f->q[3];
  // atan2 of half of both arguments: the same quotient exactly (halving is exact), 2 mul fewer
  *roll = atan2f(w * x + y * z, 0.5f - (x * x + y * y));
  const float sp = 2.0f * (w * y - z * x);
  const float cp2 = 1.0f - sp * sp;
  *pitch = atan2f(sp, cp2 > 0.0f ? sqrtf(cp2) : 0.0f);
  *yaw = atan2f(w * z + x * y, 0.5f - (y * y + z * z));
}

#ifdef QF_RUNTIME_PARAMS
extern "C" int qf_sizeof_state(void) { return (int)sizeof(QFilter); }

// step k's outputs of the host runs (qf_run, qf_run_hdt): the quaternion, bias and flags
static void qf_store(const QFilter& f, int k, double* quat_out, double* bias_out,
                     uint8_t* flags_out) {
  for (int i = 0; i < 4; i++) quat_out[4 * k + i] = (double)f.q[i];
  if (bias_out)
    for (int i = 0; i < 3; i++) bias_out[3 * k + i] = (double)f.b[i];
  if (flags_out) flags_out[k] = f.flags;
}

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
    qf_store(f, k, quat_out, bias_out, flags_out);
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
  if (!(k < 1.0f) || f->init < QF_INIT_STEPS) {
    k = 1.0f;
  } else {  // the integral term: b -= (k e / QF_SEA_TAU_HDT_I) R^T z, the gyro's vertical bias
    float v[3], z[3] = {0.0f, 0.0f, 1.0f};  // (on the stack: SRAM is short; smaller than
    qrot(f->q + 1, -f->q[0], z, v);          // the formula) R^T z
    axpy3(f->b, v, -k * e * (1.0f / QF_SEA_TAU_HDT_I));
  }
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

#ifdef QF_RUNTIME_PARAMS
extern "C" int qf_run_hdt(const QfParams* p, int n, const double* gyr, const double* acc,
                          double dt, const double* hdt_yaw, const double* hdt_dt, int mode,
                          double* quat_out, double* bias_out, uint8_t* flags_out) {
  if (!p || !gyr || !acc || !hdt_yaw || !hdt_dt || !quat_out || n < 0) return -1;
  QFilter f;
  qf_init(&f);
  const float m[3] = {0.0f, 0.0f, 0.0f};
  for (int k = 0; k < n; k++) {
    if (hdt_yaw[k] == hdt_yaw[k]) qf_heading(&f, (float)hdt_yaw[k], (float)hdt_dt[k]);
    float g[3], a[3];
    for (int i = 0; i < 3; i++) {
      g[i] = (float)gyr[3 * k + i];
      a[i] = (float)acc[3 * k + i];
    }
    qf_update(&f, g, a, m, (uint8_t)(mode & QF_SEA), (float)dt, p);
    qf_store(f, k, quat_out, bias_out, flags_out);
  }
  return 0;
}
#endif
