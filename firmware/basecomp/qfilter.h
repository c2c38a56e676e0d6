// The "onboard" orientation estimator: a quaternion complementary filter for the ATmega328P,
// float32, one call per loop iteration (thesis_lib.estimators.orientation "onboard"; design in
// notebooks/10_estimators.ipynb and thesis_lib/estimators/orientation/qfilter.py).
//
// What it fixes in the thesis's three Euler-angle Kalman filters (notebook 10), and how it
// stays robust under fast translation, taps and magnetic disturbances (issue 19):
//  * attitude is a unit quaternion q = [w, x, y, z], sensor -> earth (ENU, magnetic north),
//    v_E = q v_S q*: no gimbal lock, no angle wrap, body rates integrated as body rates
//    (q <- q * exp(w dt / 2), exact to 1e-6 up to 0.5 rad per step);
//  * gyro bias in 3-D, at rest and in motion (issue 19: a ship never rests). Rest: the gyro
//    within rest_gyr and the accelerometer vector within rest_acc of the samples at which the
//    steady spell began (steady whatever the bias; a slow turn about a tilted axis moves the
//    accelerometer away), |a| within rest_acc of 1 g and |w - b| below QF_REST_MAX_RATE (a
//    slow steady turn about the vertical is not a bias), all for tau_rest s; then the bias
//    follows the gyro's mean. In motion (|w - b| below QF_BIAS_MAX_RATE, which also bounds
//    it) the bias integrates the corrections, the integral term of a PI loop (Mahony; VQF
//    estimates the bias in motion too): a bias error db turns the estimate by R db dt a step,
//    which the corrections undo, e = -R db dt, so b -= (N / tau) R^T e. tau = QF_BIAS_TAU0
//    (fast) until a rest has measured the bias, tau_bias (slow) after: a bias learned from
//    corrections carries the accelerometer's errors (linear acceleration) into the gyro. The
//    bias work runs on every QF_BIAS_EVERY-th step, which skips the magnetometer (its
//    heading correction and verdict held from the step before): the AVR's worst step stays
//    below 48 000 cycles;
//  * accelerometer correction only about the horizontal earth axes, towards the specific
//    force low-passed in the earth frame (tau_lp; linear accelerations average out there, as
//    the velocity stays bounded). EVERY sample enters the low-pass: leaving out samples by
//    their |a| (a gate on taps) biases the mean as soon as the motion is not symmetric in |a|
//    (5.5 g translation along a tilted axis). Instead the correction's gain (time constant
//    tau_acc) is divided by 1 + motion / acc_gate, motion = ||a| - 1 g| low-passed over tau_lp:
//    while the low-pass has seen strong linear accelerations, the gyro carries the tilt;
//  * magnetometer correction only about the vertical earth axis (heading), skipped when the
//    field's norm or dip differ from a reference learned on the way (disturbances); a field
//    that stays different for t_newref seconds becomes the new reference. The dip is taken
//    against the low-passed specific force lp (the filter's own vertical), so a tilt error
//    (start-up, a step the gyro did not see) does not make the undisturbed field "disturbed".
//
// Inputs: gyro in rad/s, accelerometer in g (1 g = 1; any unit scaled so that gravity is 1),
// magnetometer in any unit, dt in s. AVR cost (make bench, BROAD 02 replayed on the emulated
// UNO): mean 40 660, max 45 360 cycles per update (target 48 000). One implementation: the
// firmware builds it with the parameters as compile-time constants (QF_DEFAULT_*); the host
// shared library
// (make -C firmware qfilter-lib, QF_RUNTIME_PARAMS) takes a QfParams struct. Every number
// of qfilter.cpp that is not exact mathematics is a QF_* define here, and the Python side
// (thesis_lib/estimators/orientation/qfilter.py) reads them all from this file.
// Pure code: no Arduino headers.
#ifndef BASECOMP_QFILTER_H
#define BASECOMP_QFILTER_H

#include <stdint.h>

// Default parameters: tuned on the shared BROAD trials only, at 285.7 and 47.6 Hz
// (thesis_lib/studies/estimators.py: tune_onboard, seeded; notebook 10).
#define QF_DEFAULT_TAU_LP 1.5f        // s, low-pass of the earth-frame specific force
#define QF_DEFAULT_TAU_ACC 2.0f       // s, accelerometer (tilt) correction time constant
#define QF_DEFAULT_TAU_MAG 6.0f       // s, magnetometer (heading) correction time constant
#define QF_DEFAULT_ACC_GATE 10.0f     // g: the tilt gain halves when the motion level is this
#define QF_DEFAULT_REST_GYR 0.02f     // rad/s: |g - g at the spell's start| below this: steady
#define QF_DEFAULT_REST_ACC 0.03f     // g: |a - a at the spell's start|, ||a| - 1| below this
#define QF_DEFAULT_TAU_REST 1.0f      // s: rest this long, then the bias follows the gyro
#define QF_DEFAULT_MAG_NORM 0.04f     // relative: reject |m| further than this from the reference
#define QF_DEFAULT_MAG_DIP 0.04f      // reject sin(dip) further than this from the reference
#define QF_DEFAULT_T_NEWREF 60.0f     // s: a rejected field this long becomes the reference
#define QF_DEFAULT_TAU_BIAS 100.0f    // s: the bias's time constant in motion after a rest
                                      // (not tuned: BROAD's trials begin at rest, see
                                      // studies/estimators.py)

struct QfParams {
  float tau_lp, tau_acc, tau_mag, acc_gate, rest_gyr, rest_acc, tau_rest, mag_norm, mag_dip,
      t_newref, tau_bias;
};

// Fixed constants (not tuned; the Python mirror reads them from here under the same names).
// Start-up: the first QF_INIT_STEPS steps correct with gain 1 (tilt and heading converge in a
// few steps from any start but upside down) and take every field as the reference.
#define QF_INIT_STEPS 20
#define QF_REST_MAX_RATE 0.15f   // rad/s: |w - b| above this is never rest, however steady
#define QF_REST_SPEEDUP 4.0f     // at rest tilt and heading corrections run this much faster
#define QF_MAG_MIN_HORIZ2 0.01f  // (horizontal / |m|)^2 below this: field too near vertical
                                 // (within 6 deg) for a heading
#define QF_RENORM_TOL 1.0e-4f    // |q|^2 - 1 within this: one Newton step renormalises
#define QF_BIAS_EVERY 8          // bias work every 8th step (a power of 2), none on the
                                 // magnetometer's: the AVR's worst step stays short
#define QF_BIAS_MAX_RATE 1.0f    // rad/s: above this |w - b| no bias is learned in motion
                                 // (which also bounds the bias learned: within this of g)
#define QF_BIAS_TAU0 10.0f        // s: the bias's time constant in motion until a rest
#define QF_EPS 1.0e-6f           // g: keeps acc_gate / (acc_gate + motion) finite at 0 / 0

// (issue 19) Sea mode: qf_update's mag_ok argument carries QF_SEA (bit 1) when the heading
// comes from the ship's gyrocompass (protocol 3 H1, qf_heading); then the magnetometer is not
// used, and, because a ship never rests:
//  * no rest detection. On a calm sea (sea state 2) the default detector fired on the wave
//    motion (the gyro within rest_gyr and the accelerometer within rest_acc of a spell's start
//    for tau_rest near a roll's turning points): the bias followed the gyro's mean over such
//    a spell, the ship's rate included, and the first "rest" switched the bias to tau_bias
//    (100 s) half-learned -- a steady tilt error of 1-2 deg (the twin, sea state 2, 0 m);
//  * the bias is learned in motion from the corrections with QF_SEA_TAU_BIAS, and its
//    vertical part from the gyrocompass heading (qf_heading's integral term, QF_SEA_TAU_HDT_I);
//  * the accelerometer's low-pass and correction take QF_SEA_TAU_LP and QF_SEA_TAU_ACC.
// Chosen on the emulated GY-87's own words (sea states 2, 4, 6 at 0 and 15 m, datasheet
// sensors: the words the firmware read, replayed through this code; PROTOCOL.md "H").
#define QF_SEA 0x02
#define QF_SEA_TAU_LP 1.0f      // s: sea mode's earth-frame specific-force low-pass
#define QF_SEA_TAU_ACC 3.0f     // s: sea mode's tilt correction time constant
#define QF_SEA_TAU_BIAS 6.0f    // s: sea mode's bias time constant (corrections' integral)
#define QF_SEA_TAU_HDT_I 10.0f  // s: integral time of the gyrocompass heading correction
// The bias is unknown when a ship's antenna is switched on: the three time constants above are
// short enough to learn it within seconds, and let the waves' heave and sway into the tilt and
// the bias. After QF_SEA_T_SETTLE s at sea (QFilter.t_sea) they are QF_SEA_SLOW times longer
// (sea state 6, 15 m, the estimate alone on the twin's words over 20-300 s: 93 % in the beam
// without this step, 99.7 % with it).
#define QF_SEA_T_SETTLE 30.0f  // s at sea before the time constants lengthen
#define QF_SEA_SLOW 1.6f       // and by how much

// Flags of the last update (QFilter.flags).
#define QF_FLAG_ACC_USED 0x01
#define QF_FLAG_MAG_USED 0x02
#define QF_FLAG_REST 0x04
#define QF_FLAG_MAG_REJECTED 0x08

struct QFilter {
  float q[4];          // w, x, y, z (sensor -> ENU)
  float b[3];          // gyro bias (rad/s)
  float lp[3];         // low-passed specific force in the estimate's earth frame (g)
  float g_ref[3];      // gyro at the start of the steady spell (rest detection)
  float a_ref[3];      // accelerometer (sensor frame) likewise
  float g_sum[3];      // sum of the steady g - b since the last bias step
  float motion;        // ||a| - 1| low-passed over tau_lp (g): the linear-acceleration level
  float m_norm, m_dip;  // magnetometer reference: norm and sin(dip) = m_E . lp / (|m| |lp|)
  float t_rest;        // s at rest so far
  float t_rej;         // s of continuous magnetometer rejection
  float h_mag;         // half the last step's heading correction (rad), held on bias steps
  float t_sea;         // s in sea mode (QF_SEA), up to QF_SEA_T_SETTLE
  uint8_t init;        // bits 0-6: steps, to QF_INIT_STEPS (start-up: full-gain corrections),
                       // then round every QF_BIAS_EVERY (bias steps); bit 7: a rest has
                       // measured the bias (then tau_bias in motion)
  uint8_t flags;       // QF_FLAG_* of the last update
};

#ifdef QF_RUNTIME_PARAMS
#define QF_PARAMS_ARG , const QfParams* p
#else
#define QF_PARAMS_ARG
#endif

void qf_init(QFilter* f);
// out = a x b (out must not be a or b); shared with lever_arm.cpp (flash).
void qf_cross(const float a[3], const float b[3], float out[3]);
// One step: gyro g (rad/s), accelerometer a (g), magnetometer m (any unit, ignored when
// mag_ok == 0), step dt (s). A sample with |a| = 0 (or NaN) changes nothing.
void qf_update(QFilter* f, const float g[3], const float a[3], const float m[3], uint8_t mag_ok,
               float dt QF_PARAMS_ARG);
// ZYX roll, pitch, yaw (rad) of q; yaw relative to magnetic north in ENU (x east).
void qf_euler(const QFilter* f, float* roll, float* pitch, float* yaw);

#ifdef QF_RUNTIME_PARAMS
extern "C" {
// Host library (ctypes): run the filter over n samples (row-major n x 3 doubles), write the
// n x 4 quaternions (doubles). dt is one value (constant rate) or NULL with dts[n].
// mag may be NULL (no magnetometer). Returns 0, or -1 on a NULL argument.
int qf_run(const QfParams* p, int n, const double* gyr, const double* acc, const double* mag,
           double dt, const double* dts, double* quat_out, double* bias_out, uint8_t* flags_out);
int qf_sizeof_state(void);
// (issue 19) the firmware's H1 loop over n samples: before step k, when hdt_yaw[k] is finite,
// qf_heading(hdt_yaw[k] (ENU yaw, rad), hdt_dt[k]); each step qf_update with mag_ok =
// mode & QF_SEA (QF_SEA: the firmware's H1; 0: the default mode without magnetometer).
// Outputs as qf_run. Returns 0, or -1 on a NULL argument.
int qf_run_hdt(const QfParams* p, int n, const double* gyr, const double* acc, double dt,
               const double* hdt_yaw, const double* hdt_dt, int mode, double* quat_out,
               double* bias_out, uint8_t* flags_out);
}
#endif

// ---- (issue 19, protocol 3 H1) heading from the ship's gyrocompass ----------------------
// With H1 the loop runs qf_update with mag_ok = QF_SEA (sea mode, above) and, for each valid NMEA HDT sentence,
// qf_heading: a rotation about the earth's vertical that takes the fraction min(1, dt /
// QF_TAU_HDT) of the way from the filter's yaw to the given one (the whole way during
// start-up, QF_INIT_STEPS, and after a silence of QF_TAU_HDT or longer). Mirrored by
// thesis_lib.estimators.orientation.qfilter.heading_step.
// A proportional correction alone leaves a steady yaw lag of bias x QF_TAU_HDT from the gyro
// bias about the vertical, which nothing else observes with the magnetometer off (with 2 s
// the twin's 0.8 deg/s z bias lagged 1.6 deg); a gyrocompass is accurate (0.1 deg at 10 Hz),
// so the time constant is short (lag 0.2 deg, the sentence noise passed ~0.05 deg), and an
// integral term learns that bias: b -= (k e / QF_SEA_TAU_HDT_I) R^T z for each sentence with
// k = dt / QF_TAU_HDT < 1 (not during start-up or after a silence).
#define QF_TAU_HDT 0.25f  // s: time constant of the gyrocompass heading correction
// yaw: ENU yaw (rad, x east: pi/2 - the true heading); dt: s since the previous sentence.
void qf_heading(QFilter* f, float yaw, float dt);

#endif
