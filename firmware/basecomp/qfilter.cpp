#include "qfilter.h"

#include <math.h>

#ifdef QF_RUNTIME_PARAMS
#define P_(name, field) (p->field)
#else
#define P_(name, field) (QF_DEFAULT_##name)
#endif

static const float QF_HALF_PI = 1.57079632679490f;

static float sq3(const float v[3]) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; }

// out = a * b (Hamilton product)
static void qmul(const float a[4], const float b[4], float out[4]) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

// out = q v q* (sign = 1) or q* v q (sign = -1): t = 2 u x v, out = v + w t + u x t
static void qrot(const float q[4], const float v[3], float out[3], float sign) {
  const float ux = sign * q[1], uy = sign * q[2], uz = sign * q[3], w = q[0];
  const float tx = 2.0f * (uy * v[2] - uz * v[1]);
  const float ty = 2.0f * (uz * v[0] - ux * v[2]);
  const float tz = 2.0f * (ux * v[1] - uy * v[0]);
  out[0] = v[0] + w * tx + (uy * tz - uz * ty);
  out[1] = v[1] + w * ty + (uz * tx - ux * tz);
  out[2] = v[2] + w * tz + (ux * ty - uy * tx);
}

static void qnormalize(float q[4]) {
  const float n = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const float k = 1.0f / n;
  for (uint8_t i = 0; i < 4; i++) q[i] *= k;
}

// q <- r * q with the small earth-frame rotation r = [1, e/2] (e = rotation vector, rad)
static void qcorrect_earth(float q[4], float ex, float ey, float ez) {
  const float r[4] = {1.0f, 0.5f * ex, 0.5f * ey, 0.5f * ez};
  float t[4];
  qmul(r, q, t);
  for (uint8_t i = 0; i < 4; i++) q[i] = t[i];
}

// b -= k * (q* e q): bias update from an earth-frame correction vector e
static void bias_from_correction(QFilter* f, float k, float ex, float ey, float ez) {
  const float e[3] = {ex, ey, ez};
  float eb[3];
  qrot(f->q, e, eb, -1.0f);
  for (uint8_t i = 0; i < 3; i++) f->b[i] -= k * eb[i];
}

void qf_init(QFilter* f) {
  f->q[0] = 1.0f;
  f->q[1] = f->q[2] = f->q[3] = 0.0f;
  f->b[0] = f->b[1] = f->b[2] = 0.0f;
  f->lp[0] = f->lp[1] = 0.0f;
  f->lp[2] = 1.0f;
  f->m_norm = f->m_dip = 0.0f;
  f->t_rest = f->t_rej = 0.0f;
  f->init = 0;
  f->flags = 0;
}

// Heading error of q: angle of the horizontal earth-frame field from north (+y), rad.
// Returns 0 and sets *ok = 0 when the field is unusable. Also reports norm and sin(dip).
static float heading_error(const float q[4], const float m[3], float* norm, float* dip,
                           uint8_t* ok) {
  float me[3];
  qrot(q, m, me, 1.0f);
  const float n2 = sq3(m);
  const float h2 = me[0] * me[0] + me[1] * me[1];
  *ok = 0;
  *norm = 0.0f;
  *dip = 0.0f;
  if (!(n2 > 0.0f) || !(h2 > 0.01f * n2)) return 0.0f;  // no field, or within ~6 deg of vertical
  *norm = sqrtf(n2);
  *dip = me[2] / *norm;
  *ok = 1;
  return atan2f(-me[0], me[1]);
}

static void initialise(QFilter* f, const float a[3], const float m[3], uint8_t mag_ok,
                       float an) {
  // tilt: the smallest rotation taking the measured up (a / |a|) to earth z
  const float ux = a[0] / an, uy = a[1] / an, uz = a[2] / an;
  if (uz > -0.999f) {
    f->q[0] = 1.0f + uz;
    f->q[1] = uy;
    f->q[2] = -ux;
    f->q[3] = 0.0f;
  } else {  // upside down: half a turn about x
    f->q[0] = 0.0f;
    f->q[1] = 1.0f;
    f->q[2] = f->q[3] = 0.0f;
  }
  qnormalize(f->q);
  if (mag_ok) {
    float norm, dip;
    uint8_t ok;
    const float psi = heading_error(f->q, m, &norm, &dip, &ok);
    if (ok) {  // the whole heading error at once, about earth z
      const float r[4] = {cosf(0.5f * psi), 0.0f, 0.0f, -sinf(0.5f * psi)};
      float t[4];
      qmul(r, f->q, t);
      for (uint8_t i = 0; i < 4; i++) f->q[i] = t[i];
      qnormalize(f->q);
      f->m_norm = norm;
      f->m_dip = dip;
    }
  }
  f->init = 1;
}

void qf_update(QFilter* f, const float g[3], const float a[3], const float m[3], uint8_t mag_ok,
               float dt QF_PARAMS_ARG) {
  const float an = sqrtf(sq3(a));
  f->flags = 0;
  if (!(an > 0.0f)) return;  // no accelerometer direction (all zero or NaN): hold
  if (!f->init) {
    initialise(f, a, m, mag_ok, an);
    return;
  }
  // 1. gyro: q <- q * exp(w dt / 2), w = g - b; cos and sin(x)/x by their series to x^4
  // (error < 1e-6 for a half-angle x < 0.27 rad, i.e. 1500 deg/s at 50 Hz)
  const float w[3] = {g[0] - f->b[0], g[1] - f->b[1], g[2] - f->b[2]};
  const float h = 0.5f * dt;
  const float x2 = h * h * sq3(w);
  const float c = 1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f));
  const float s = h * (1.0f - x2 * ((1.0f / 6.0f) - x2 * (1.0f / 120.0f)));
  const float dq[4] = {c, s * w[0], s * w[1], s * w[2]};
  float t[4];
  qmul(f->q, dq, t);
  for (uint8_t i = 0; i < 4; i++) f->q[i] = t[i];

  // 2. rest: |w| small and |a| close to 1 g for tau_rest s -> the bias follows the gyro
  const float dev = an - 1.0f;
  const float rg = P_(REST_GYR, rest_gyr);
  if (sq3(w) < rg * rg && dev < 0.05f && dev > -0.05f) {
    f->t_rest += dt;
  } else {
    f->t_rest = 0.0f;
  }
  const float tau_rest = P_(TAU_REST, tau_rest);
  if (f->t_rest >= tau_rest) {
    const float k = dt / tau_rest;
    for (uint8_t i = 0; i < 3; i++) f->b[i] += k * (g[i] - f->b[i]);
    f->flags |= QF_FLAG_REST;
  }

  const float ki_dt = P_(KI, ki) * dt;
  // 3. accelerometer: low-pass the specific force in the earth frame (samples within acc_gate
  // of 1 g only), then rotate the earth frame about a horizontal axis towards it, slowly; the
  // stored low-pass is rotated with the estimate so that it stays in the same frame
  const float gate = P_(ACC_GATE, acc_gate);
  if (dev < gate && dev > -gate) {
    float ae[3];
    qrot(f->q, a, ae, 1.0f);
    float kl = dt / P_(TAU_LP, tau_lp);
    if (kl > 1.0f) kl = 1.0f;
    for (uint8_t i = 0; i < 3; i++) f->lp[i] += kl * (ae[i] - f->lp[i]);
    f->flags |= QF_FLAG_ACC_USED;
  }
  {
    const float ln = sqrtf(sq3(f->lp));
    if (ln > 0.0f) {
      const float ex = f->lp[1] / ln, ey = -f->lp[0] / ln;  // (lp x z) / |lp|: sin(tilt) axis
      float k = dt / P_(TAU_ACC, tau_acc);
      if (k > 1.0f) k = 1.0f;
      qcorrect_earth(f->q, k * ex, k * ey, 0.0f);
      // the same small rotation of lp (first order: lp += k e x lp)
      const float l0 = f->lp[0], l1 = f->lp[1], l2 = f->lp[2];
      f->lp[0] = l0 + k * (ey * l2);
      f->lp[1] = l1 - k * (ex * l2);
      f->lp[2] = l2 + k * (ex * l1 - ey * l0);
      bias_from_correction(f, ki_dt, ex, ey, 0.0f);
    }
  }

  // 4. magnetometer: rotate about earth z only, when norm and dip match the reference
  if (mag_ok) {
    float norm, dip;
    uint8_t ok;
    const float psi = heading_error(f->q, m, &norm, &dip, &ok);
    if (ok) {
      if (!(f->m_norm > 0.0f)) {  // first field seen: take it as the reference
        f->m_norm = norm;
        f->m_dip = dip;
      }
      const float dn = norm - f->m_norm, dd = dip - f->m_dip;
      const float tol = P_(MAG_NORM, mag_norm) * f->m_norm;
      const float dtol = P_(MAG_DIP, mag_dip);
      const float t_new = P_(T_NEWREF, t_newref);
      if (dn < tol && dn > -tol && dd < dtol && dd > -dtol) {
        float k = dt / P_(TAU_MAG, tau_mag);
        if (k > 1.0f) k = 1.0f;
        qcorrect_earth(f->q, 0.0f, 0.0f, -k * psi);
        bias_from_correction(f, ki_dt, 0.0f, 0.0f, -psi);
        const float kr = dt / t_new;  // the reference follows slow changes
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
  qnormalize(f->q);
}

void qf_euler(const QFilter* f, float* roll, float* pitch, float* yaw) {
  const float w = f->q[0], x = f->q[1], y = f->q[2], z = f->q[3];
  *roll = atan2f(2.0f * (w * x + y * z), 1.0f - 2.0f * (x * x + y * y));
  float sp = 2.0f * (w * y - z * x);
  if (sp > 1.0f) sp = 1.0f;
  if (sp < -1.0f) sp = -1.0f;
  *pitch = (sp >= 1.0f) ? QF_HALF_PI : (sp <= -1.0f) ? -QF_HALF_PI : asinf(sp);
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
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  for (int k = 0; k < n; k++) {
    float g[3], a[3], m[3];
    for (int i = 0; i < 3; i++) {
      g[i] = (float)gyr[3 * k + i];
      a[i] = (float)acc[3 * k + i];
      m[i] = mag ? (float)mag[3 * k + i] : zero[i];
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
