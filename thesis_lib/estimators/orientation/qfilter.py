"""The package's own estimator, the one the firmware runs (``firmware/basecomp/qfilter.cpp``).

A quaternion complementary filter designed for the ATmega328P in float32 at 50 Hz, from what
goes wrong with the thesis's three Euler-angle Kalman filters (notebook 10):

1. **Attitude as a unit quaternion** (sensor → ENU). Body rates are integrated as body rates,
   ``q ← q ⊗ exp(ω Δt / 2)`` (the thesis adds ``gx, gy, gz`` to roll, pitch, yaw as if they were
   Euler-angle rates), no gimbal lock at pitch ±90°, no wrap at ±180°.
2. **Gyro bias in 3-D**, learned at rest and, since issue 19, in motion (a ship never
   rests). Rest: the gyro within ``rest_gyr`` and the accelerometer vector within ``rest_acc``
   of the samples at which the steady spell began (steady whatever the bias, as the MPU6050's
   of several °/s; a slow turn about a tilted axis moves the accelerometer away),
   ``||a| − 1 g| < rest_acc`` and ``|ω − b| <`` :data:`QF_REST_MAX_RATE` (a slow steady turn
   about the vertical is not a bias), for ``tau_rest`` s; then the bias follows the gyro's
   mean (time constant ``tau_rest``). In motion, while ``|ω − b| <`` :data:`QF_BIAS_MAX_RATE`
   (which also bounds the bias learned), the bias integrates the corrections: the integral
   term of a PI loop (as Mahony's; VQF estimates the bias in motion too). A bias error ``δb``
   turns the estimate by ``R δb Δt`` a step, which the corrections ``e`` (earth frame) undo,
   ``e = −R δb Δt``, so ``b ← b − (N / τ) Rᵀ e`` learns ``δb`` with the time constant ``τ``:
   :data:`QF_BIAS_TAU0` (fast) until a rest has measured the bias, ``tau_bias`` (slow) after —
   a bias learned from corrections inherits the accelerometer's errors (linear accelerations
   tilt it by bias × ``tau_acc``). The bias work runs on every :data:`QF_BIAS_EVERY`-th step
   (``N`` steps' worth at once), and those steps take no magnetometer sample: their heading
   correction and its verdict are the last step's (the AVR's worst step stays short).
3. **Accelerometer correction of tilt only**, about horizontal earth axes, time constant
   ``tau_acc`` s, towards the specific force **low-passed in the earth frame** (``tau_lp`` s):
   there linear accelerations average out, as the velocity of a hand-held or ship-borne base
   stays bounded, while gravity does not (the thesis trusts every accelerometer sample with a
   fixed Kalman gain). **Every** sample enters the low-pass: leaving samples out by their
   ``|a|`` (a gate on taps, as this filter had before issue 19) biases the mean whenever the
   motion is not symmetric in ``|a|`` — BROAD's fast translation (up to 5.5 g) then tilted the
   estimate by 5° to 80°. Instead the correction's gain is divided by
   ``1 + motion / acc_gate``, ``motion`` = ``||a| − 1 g|`` low-passed over ``tau_lp``: while
   the low-pass has seen strong linear accelerations the gyro carries the tilt
   (``acc_gate = 0``: gyro only). The stored low-pass is rotated with every correction, so it
   stays in the estimate's frame (an almost inertial frame, as VQF's).
4. **Magnetometer correction of heading only**, about the earth's vertical (the thesis's Eq 3.11
   puts magnetometer errors into the yaw and, through the tilt compensation, takes tilt errors
   into it), time constant ``tau_mag``, and skipped while the field's norm or dip differ from
   a reference (relative ``mag_norm``, ``mag_dip`` in sin(dip)): disturbances. The dip is
   taken against the low-passed specific force (the filter's own vertical), so a tilt error
   does not make the undisturbed field look disturbed. The reference follows slow changes, and
   a field that stays different for ``t_newref`` s is adopted.

5. **Sea mode** (issue 19, ``QF_SEA``; the firmware with the gyrocompass heading ``H1``,
   :func:`run_hdt`, ``reference(hdt=..., sea=True)``): a ship never rests, and on a calm sea
   the rest detector above took the slow wave motion near a roll's turning point for rest,
   learned the ship's rate as gyro bias and then froze it with ``tau_bias``; so no rest
   detection, the bias learned in motion with :data:`QF_SEA_TAU_BIAS`, the accelerometer's
   :data:`QF_SEA_TAU_LP` and :data:`QF_SEA_TAU_ACC` (all three :data:`QF_SEA_SLOW` times
   longer after :data:`QF_SEA_T_SETTLE` s at sea: fast to learn the bias at switch-on, then
   slower to keep the waves' heave and sway out), no magnetometer, and each gyrocompass
   heading (``qf_heading``: a fraction ``dt / QF_TAU_HDT`` of the yaw error) with an integral
   term, ``b ← b − (k e / QF_SEA_TAU_HDT_I) Rᵀ z``, that learns the bias about the vertical.

Start-up: the first :data:`QF_INIT_STEPS` steps correct tilt and heading with gain 1 and take
every field as the magnetometer reference (they converge in a few steps from any start but
upside down).

One implementation: the C source is compiled into the firmware (parameters as compile-time
constants) and into a host shared library (``make -C firmware qfilter-lib``) that
:func:`run` calls through :mod:`ctypes`. :func:`reference` is a plain-numpy float64 rewrite of
the same equations (a per-sample Python loop, slow) to check the C against.

Every number of the C that is not exact mathematics is a ``QF_*`` define of ``qfilter.h``;
:data:`CONSTANTS` reads them all and the mirror uses them under the same names
(``tests/test_orientation.py`` fails when C and Python drift).

Units: gyro rad/s, accelerometer in **g** (specific force; gravity reads 1), magnetometer any
unit, Δt in s.

Firmware: `qfilter.cpp`, `qfilter_step.cpp`
"""
from __future__ import annotations

import ctypes
import math
import re
import subprocess
from pathlib import Path

import numpy as np

from thesis_lib.paths import FIRMWARE
from thesis_lib.estimators.orientation import quat

__all__ = ["PARAM_NAMES", "DEFAULTS", "CONSTANTS", "QF_INIT_STEPS", "QF_REST_MAX_RATE", "QF_REST_SPEEDUP", "QF_MAG_MIN_HORIZ2", "QF_RENORM_TOL", "QF_EPS", "QF_BIAS_EVERY",
           "QF_BIAS_MAX_RATE", "QF_BIAS_TAU0", "FLAG_ACC_USED",
           "FLAG_MAG_USED", "FLAG_REST", "FLAG_MAG_REJECTED", "OnboardLibraryError",
           "library_path", "library", "run", "reference", "read_header", "MAKE_COMMAND",
           "QF_TAU_HDT", "heading_step", "heading_step_c", "QF_SEA", "QF_SEA_TAU_LP", "QF_SEA_TAU_ACC",
           "QF_SEA_TAU_BIAS", "QF_SEA_TAU_HDT_I", "QF_SEA_T_SETTLE", "QF_SEA_SLOW", "run_hdt"]

SOURCE = FIRMWARE / "basecomp" / "qfilter.cpp"
HEADER = FIRMWARE / "basecomp" / "qfilter.h"
MAKE_COMMAND = "make -C firmware qfilter-lib"
PARAM_NAMES = ("tau_lp", "tau_acc", "tau_mag", "acc_gate", "rest_gyr", "rest_acc", "tau_rest",
               "mag_norm", "mag_dip", "t_newref", "tau_bias")
"""The run-time parameters, in the order of ``struct QfParams``; ``QF_DEFAULT_<NAME>`` each."""

_DEFINE = re.compile(r"^#define\s+(QF_[A-Z0-9_]+)\s+([-+0-9.eExX]+?)f?(?:\s|$)", re.M)


def read_header(path: Path = HEADER) -> dict[str, float]:
    """Every numeric ``#define QF_*`` of ``qfilter.h``, by its C name (one source for C and
    Python: the firmware's defaults, its fixed constants and flag bits).

    Raises
    ------
    RuntimeError
        If a parameter of :data:`PARAM_NAMES` has no ``QF_DEFAULT_*`` define.
    """
    out: dict[str, float] = {}
    for name, value in _DEFINE.findall(Path(path).read_text()):
        out[name] = float(int(value, 16)) if value.lower().startswith("0x") else float(value)
    for name in PARAM_NAMES:
        if f"QF_DEFAULT_{name.upper()}" not in out:
            raise RuntimeError(f"{path}: no '#define QF_DEFAULT_{name.upper()} <float>f'")
    return out


CONSTANTS: dict[str, float] = read_header()
"""Every ``QF_*`` number of ``qfilter.h`` by its C name (the mirror below uses these)."""

QF_INIT_STEPS = int(CONSTANTS["QF_INIT_STEPS"])
"""Start-up steps with full-gain corrections."""
QF_REST_MAX_RATE = CONSTANTS["QF_REST_MAX_RATE"]
"""rad/s: above this |ω − b| is never rest, however steady."""
QF_REST_SPEEDUP = CONSTANTS["QF_REST_SPEEDUP"]
"""At rest the tilt and heading corrections run this much faster (the accelerometer is
gravity then)."""
QF_MAG_MIN_HORIZ2 = CONSTANTS["QF_MAG_MIN_HORIZ2"]
"""(horizontal field / |m|)² below which the field gives no heading."""
QF_RENORM_TOL = CONSTANTS["QF_RENORM_TOL"]
"""||q|² − 1| below which the C renormalises by one Newton step (the mirror divides exactly)."""
QF_EPS = CONSTANTS["QF_EPS"]
"""g: keeps ``acc_gate / (acc_gate + motion)`` finite when both are 0."""
QF_BIAS_EVERY = int(CONSTANTS["QF_BIAS_EVERY"])
"""The bias is updated on every ``QF_BIAS_EVERY``-th step after start-up (with that many steps'
worth of gain), and those steps take no magnetometer sample (their heading correction is the
last step's, held): on the AVR the two never add up in one step."""
QF_BIAS_MAX_RATE = CONSTANTS["QF_BIAS_MAX_RATE"]
"""rad/s: above this |ω − b| no bias is learned in motion."""
QF_BIAS_TAU0 = CONSTANTS["QF_BIAS_TAU0"]
"""s: the time constant of the first bias learned in motion (it grows by the time learned, up
to ``tau_bias``; a rest sets it to ``tau_bias``)."""
FLAG_ACC_USED, FLAG_MAG_USED, FLAG_REST, FLAG_MAG_REJECTED = (
    int(CONSTANTS[f"QF_FLAG_{n}"]) for n in ("ACC_USED", "MAG_USED", "REST", "MAG_REJECTED"))


def _read_defaults() -> dict[str, float]:
    """The firmware's ``QF_DEFAULT_*`` constants, read from ``qfilter.h`` (one source)."""
    return {name: CONSTANTS[f"QF_DEFAULT_{name.upper()}"] for name in PARAM_NAMES}


DEFAULTS: dict[str, float] = _read_defaults()
"""Default (tuned) parameters, as compiled into the firmware."""


class OnboardLibraryError(RuntimeError):
    """The host build of the C estimator is missing and could not be built."""


class _Params(ctypes.Structure):
    _fields_ = [(n, ctypes.c_float) for n in PARAM_NAMES]


def library_path() -> Path:
    """Where ``make -C firmware qfilter-lib`` writes the host library."""
    return FIRMWARE / "build" / "host" / "libqfilter.so"


_LIB: list = []


def library(build: bool = True) -> ctypes.CDLL:
    """The host shared library of ``qfilter.cpp``, built first if missing or out of date.

    Raises
    ------
    OnboardLibraryError
        If the library is absent (or older than its source) and ``make`` fails or is not
        allowed (``build=False``); the message names the command to run.
    """
    path = library_path()
    stale = (not path.exists()
             or path.stat().st_mtime < max(SOURCE.stat().st_mtime, HEADER.stat().st_mtime))
    if stale and _LIB:
        _LIB.clear()
    if _LIB:
        return _LIB[0]
    if stale:
        err = "not allowed to build (build=False)"
        if build:
            try:
                res = subprocess.run(["make", "-s", "-C", str(FIRMWARE), "qfilter-lib"],
                                     capture_output=True, text=True, timeout=300)
                err = (res.stderr or res.stdout).strip()[-800:] if res.returncode else ""
            except (OSError, subprocess.TimeoutExpired) as exc:
                err = str(exc)
        if err or not path.exists():
            raise OnboardLibraryError(
                f"the onboard estimator's host library {path} is missing or older than "
                f"{SOURCE.name}; build it with `{MAKE_COMMAND}` (needs g++). Build said: {err}")
    lib = ctypes.CDLL(str(path))
    dp = ctypes.POINTER(ctypes.c_double)
    lib.qf_run.argtypes = [ctypes.POINTER(_Params), ctypes.c_int, dp, dp, dp, ctypes.c_double,
                           dp, dp, dp, ctypes.POINTER(ctypes.c_uint8)]
    lib.qf_run.restype = ctypes.c_int
    lib.qf_sizeof_state.restype = ctypes.c_int
    _LIB.append(lib)
    return lib


def _params(params: dict) -> dict[str, float]:
    unknown = set(params) - set(PARAM_NAMES)
    if unknown:
        raise TypeError(f"onboard: unknown parameter(s) {sorted(unknown)}; known: {PARAM_NAMES}")
    p = {**DEFAULTS, **{k: float(v) for k, v in params.items()}}
    for k in ("tau_lp", "tau_acc", "tau_mag", "tau_rest", "t_newref", "tau_bias"):
        if not p[k] > 0:
            raise ValueError(f"onboard: {k} must be > 0 s, got {p[k]!r}")
    for k in ("acc_gate", "rest_gyr", "rest_acc", "mag_norm", "mag_dip"):
        if not (math.isfinite(p[k]) and p[k] >= 0):
            raise ValueError(f"onboard: {k} must be finite and >= 0, got {p[k]!r}")
    return p


def _inputs(gyr, acc_g, mag, dt):
    g = np.ascontiguousarray(gyr, dtype=float)
    a = np.ascontiguousarray(acc_g, dtype=float)
    if g.ndim != 2 or g.shape[1] != 3 or a.shape != g.shape:
        raise ValueError(f"onboard: gyr and acc must both be (N, 3), got {g.shape} and {a.shape}")
    m = None if mag is None else np.ascontiguousarray(mag, dtype=float)
    if m is not None and m.shape != g.shape:
        raise ValueError(f"onboard: mag must be (N, 3) like gyr, got {m.shape}")
    d = np.asarray(dt, dtype=float)
    if d.ndim == 0:
        if not (np.isfinite(d) and d > 0):
            raise ValueError(f"onboard: dt must be finite and > 0 s, got {float(d)!r}")
        dts = None
    else:
        if d.shape != (g.shape[0],) or not np.all(np.isfinite(d) & (d >= 0)):
            raise ValueError(f"onboard: dt must be a scalar or ({g.shape[0]},) finite values >= 0")
        dts = np.ascontiguousarray(d)
    return g, a, m, d, dts


def _outputs(n: int, return_all: bool):
    """The C runs' output arrays: quaternions (N, 4), and with ``return_all`` biases and flags."""
    return (np.empty((n, 4)), np.empty((n, 3)) if return_all else None,
            np.empty(n, np.uint8) if return_all else None)


def _dptr(x):
    return None if x is None else x.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _u8ptr(x):
    return None if x is None else x.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8))


def run(gyr, acc_g, mag, dt, *, return_all: bool = False, **params):
    """Run the C estimator (host build of the firmware's ``qfilter.cpp``) over a recording.

    Parameters
    ----------
    gyr : array (N, 3)
        rad/s.
    acc_g : array (N, 3)
        Specific force in g.
    mag : array (N, 3) or None
        Magnetometer (any unit); ``None``: no heading correction (6D).
    dt : float or array (N,)
        Step(s) in s.
    return_all : bool
        Also return the gyro bias (N, 3) and the per-step flags (N,) (``FLAG_*``).
    **params
        Any of :data:`PARAM_NAMES` (default :data:`DEFAULTS`).

    Returns
    -------
    q : ndarray (N, 4)
        ``[w, x, y, z]`` sensor → ENU (magnetic north), float32 arithmetic as on the AVR.
    """
    p = _params(params)
    g, a, m, d, dts = _inputs(gyr, acc_g, mag, dt)
    lib = library()
    q, bias, flags = _outputs(g.shape[0], return_all)
    n, ptr = g.shape[0], _dptr
    rc = lib.qf_run(ctypes.byref(_Params(**p)), n, ptr(g), ptr(a), ptr(m),
                    float(d) if dts is None else 0.0, ptr(dts), ptr(q), ptr(bias),
                    _u8ptr(flags))
    if rc != 0:
        raise RuntimeError(f"qf_run returned {rc}")
    return (q, bias, flags) if return_all else q


# --------------------------------------------------------------------------- numpy reference

_Z = np.array([0.0, 0.0, 1.0])


def _small_rotation(e: np.ndarray) -> np.ndarray:
    """The rotation by the rotation vector ``e`` (exact exponential)."""
    ang = float(np.linalg.norm(e))
    if ang == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return quat.from_axis_angle(e / ang, ang)


def reference(gyr, acc_g, mag, dt, *, return_all: bool = False, hdt=None, sea: bool = False,
              **params):
    """Plain-numpy float64 rewrite of the estimator (a Python loop: ~0.3 ms per sample).

    Same equations as the C (module docstring), written with :mod:`.quat`'s helpers and exact
    exponentials where the C uses series and first-order rotations. Arguments and result as for
    :func:`run`; ``hdt`` and ``sea`` as for :func:`run_hdt` (the firmware's ``H1`` loop: give
    ``mag=None`` with them).
    """
    p = _params(params)
    g, a, m, d, dts = _inputs(gyr, acc_g, mag, dt)
    hdt_yaw, hdt_dt = _hdt_inputs(hdt, g.shape[0])
    if sea and m is not None:
        raise ValueError("reference: sea mode (H1) takes no magnetometer: pass mag=None")
    t_sea = 0.0                     # s in sea mode: its time constants' step
    n = g.shape[0]
    out = np.empty((n, 4))
    bias_out = np.empty((n, 3))
    flags_out = np.zeros(n, np.uint8)
    q = np.array([1.0, 0.0, 0.0, 0.0])
    b = np.zeros(3)
    lp = _Z.copy()                  # low-passed earth-frame specific force (g)
    g_ref = np.zeros(3)             # gyro at the start of the steady spell
    a_ref = np.zeros(3)             # accelerometer (sensor frame) likewise
    g_sum = np.zeros(3)             # sum of the steady g - b since the last bias step
    motion = 0.0                    # ||a| - 1| low-passed over tau_lp
    ref_norm = ref_dip = 0.0        # magnetometer reference
    t_rest = t_rej = 0.0
    e_mag = 0.0                     # heading correction of the last step, held on bias steps
    mag_flags = 0                   # and its FLAG_MAG_* verdict
    rested = False                  # a rest has measured the bias
    steps = tick = 0
    for k in range(n):
        if hdt_yaw is not None and math.isfinite(hdt_yaw[k]):    # qf_heading, then the step
            q, b = _heading(q, b, float(hdt_yaw[k]), float(hdt_dt[k]), steps < QF_INIT_STEPS)
        step = float(d) if dts is None else float(dts[k])
        an = float(np.linalg.norm(a[k]))
        fl = 0
        if an > 0:
            if sea:                 # after QF_SEA_T_SETTLE s, QF_SEA_SLOW x longer
                slow = QF_SEA_SLOW if t_sea >= QF_SEA_T_SETTLE else 1.0
                t_sea += step if t_sea < QF_SEA_T_SETTLE else 0.0
                tau_lp, tau_acc = slow * QF_SEA_TAU_LP, slow * QF_SEA_TAU_ACC
                tau_bias_sea = slow * QF_SEA_TAU_BIAS
            else:
                tau_lp, tau_acc = p["tau_lp"], p["tau_acc"]
            starting = steps < QF_INIT_STEPS
            steps += 1

            def gain(tau):
                return 1.0 if starting else min(step / tau, 1.0)

            q = quat.multiply(q, _small_rotation((g[k] - b) * step))
            dev = an - 1.0
            w_rate = float(np.linalg.norm(g[k] - b))
            steady = (not sea and float(np.linalg.norm(g[k] - g_ref)) < p["rest_gyr"]
                      and float(np.linalg.norm(a[k] - a_ref)) < p["rest_acc"]
                      and w_rate < QF_REST_MAX_RATE and abs(dev) < p["rest_acc"])
            if steady:
                t_rest += step
                g_sum = g_sum + (g[k] - b)  # b is fixed between bias steps
            else:                   # not steady: a new spell may begin here
                t_rest = 0.0
                g_ref, a_ref, g_sum = g[k].copy(), a[k].copy(), np.zeros(3)
            rest = t_rest >= p["tau_rest"]
            if rest:
                fl |= FLAG_REST
            fast = QF_REST_SPEEDUP if rest else 1.0
            bias_step = False
            if not starting:
                tick += 1
                bias_step = tick % QF_BIAS_EVERY == 0

            def gain_c(tau):        # the corrections' gain, faster at rest
                return 1.0 if starting else min(fast * step / tau, 1.0)

            kl = gain(tau_lp)
            lp = lp + kl * (quat.rotate(q, a[k]) - lp)
            motion += kl * (abs(dev) - motion)
            fl |= FLAG_ACC_USED
            ka = gain_c(tau_acc) * p["acc_gate"] / (p["acc_gate"] + motion + QF_EPS)
            e = ka * np.cross(lp, _Z) / np.linalg.norm(lp)
            if bias_step:
                e[2] = e_mag        # the last step's heading correction and verdict, held
                fl |= mag_flags
                if mag_flags & FLAG_MAG_REJECTED:
                    t_rej += step
                if rest:            # at rest the bias follows the gyro's mean since the last
                    k_rest = min(QF_BIAS_EVERY * step / p["tau_rest"], 1.0)
                    b = b + k_rest * g_sum / QF_BIAS_EVERY     # k (mean(g) - b)
                    rested = True   # from now on the bias is learned slowly in motion
                elif w_rate < QF_BIAS_MAX_RATE:
                    # in motion: the integral of the corrections, e = -R db dt, with the time
                    # constant QF_BIAS_TAU0 until a rest has measured the bias, then tau_bias
                    tau = tau_bias_sea if sea else p["tau_bias"] if rested else QF_BIAS_TAU0
                    b = b - QF_BIAS_EVERY / tau * quat.rotate(quat.conjugate(q), e)
                g_sum = np.zeros(3)
            elif m is not None:
                e_mag = 0.0
                mag_flags = 0
                me = quat.rotate(q, m[k])
                norm = float(np.linalg.norm(m[k]))
                if me[0] ** 2 + me[1] ** 2 > QF_MAG_MIN_HORIZ2 * norm ** 2:
                    dip = float(me @ lp) / (norm * float(np.linalg.norm(lp)))
                    if starting or not ref_norm > 0:
                        ref_norm, ref_dip = norm, dip
                    if (abs(norm - ref_norm) < p["mag_norm"] * ref_norm
                            and abs(dip - ref_dip) < p["mag_dip"]):
                        e[2] = e_mag = -gain_c(p["tau_mag"]) * math.atan2(-me[0], me[1])
                        kr = step / p["t_newref"]
                        ref_norm += kr * (norm - ref_norm)
                        ref_dip += kr * (dip - ref_dip)
                        t_rej = 0.0
                        fl |= FLAG_MAG_USED
                        mag_flags = FLAG_MAG_USED
                    else:
                        t_rej += step
                        fl |= FLAG_MAG_REJECTED
                        mag_flags = FLAG_MAG_REJECTED
                        if t_rej >= p["t_newref"]:
                            ref_norm, ref_dip, t_rej = norm, dip, 0.0
            r = _small_rotation(e)
            q = quat.multiply(r, q)
            q = q / np.linalg.norm(q)
            lp = quat.rotate(r, lp)
        else:                       # no direction: nothing changes, and no verdict to hold
            mag_flags = 0
        out[k] = q
        bias_out[k] = b
        flags_out[k] = fl
    return (out, bias_out, flags_out) if return_all else out


# ---- (issue 19, protocol 3 H1) heading from the ship's gyrocompass ---------------------------
QF_TAU_HDT = CONSTANTS["QF_TAU_HDT"]
"""s: time constant of the gyrocompass heading correction (``qf_heading``)."""


def heading_step(q, yaw_enu: float, dt: float, starting: bool = False) -> np.ndarray:
    """One gyrocompass heading correction, as ``qf_heading`` of ``qfilter.cpp``.

    With ``H1`` the firmware runs :func:`reference`'s step without the magnetometer and, for
    each valid NMEA ``HDT`` sentence, turns the estimate about the earth's vertical by the
    fraction ``min(1, dt / QF_TAU_HDT)`` of its yaw error (the whole error while
    ``starting``, i.e. during the first ``QF_INIT_STEPS`` steps, and after a silence of
    ``QF_TAU_HDT`` or more). The earth-frame low-pass is not turned (its horizontal part is
    ~0 once the tilt has converged), as in the C.

    Parameters
    ----------
    q : (4,) array_like
        Unit quaternion ``[w, x, y, z]``, sensor → ENU.
    yaw_enu : float
        The gyrocompass heading as an ENU yaw (rad): ``π/2 − heading``.
    dt : float
        Seconds since the previous sentence.
    starting : bool
        The filter is still in its start-up steps.

    Returns
    -------
    (4,) ndarray
        The corrected quaternion.
    """
    return _heading(np.asarray(q, dtype=float), np.zeros(3), yaw_enu, dt, starting)[0]


def heading_step_c(q, lp, init_steps: int, yaw_enu: float, dt: float):
    """The C ``qf_heading`` on a state (``q``, ``lp``, steps taken), through the host library:
    returns ``(q, lp)`` after it (for the tests against :func:`heading_step`)."""
    lib = library()
    dp = ctypes.POINTER(ctypes.c_double)
    lib.qf_heading_state.argtypes = [dp, dp, ctypes.c_int, ctypes.c_double, ctypes.c_double]
    lib.qf_heading_state.restype = ctypes.c_int
    qq = np.array(q, dtype=float)
    ll = np.array(lp, dtype=float)
    if lib.qf_heading_state(qq.ctypes.data_as(dp), ll.ctypes.data_as(dp), int(init_steps),
                            float(yaw_enu), float(dt)) != 0:
        raise OnboardLibraryError("qf_heading_state: NULL argument")
    return qq, ll


# ---- (issue 19) sea mode: the firmware's H1 loop ---------------------------------------------
QF_SEA = int(CONSTANTS["QF_SEA"])
"""qf_update's ``mag_ok`` bit of sea mode (the firmware sets it with ``H1``)."""
QF_SEA_TAU_LP = CONSTANTS["QF_SEA_TAU_LP"]
"""s: the earth-frame specific-force low-pass in sea mode (``QF_SEA``, with ``H1``)."""
QF_SEA_TAU_ACC = CONSTANTS["QF_SEA_TAU_ACC"]
"""s: the tilt correction's time constant in sea mode."""
QF_SEA_TAU_BIAS = CONSTANTS["QF_SEA_TAU_BIAS"]
"""s: the bias's time constant in motion in sea mode (there is no rest at sea)."""
QF_SEA_TAU_HDT_I = CONSTANTS["QF_SEA_TAU_HDT_I"]
"""s: integral time of the gyrocompass heading correction (the gyro's vertical bias)."""
QF_SEA_T_SETTLE = CONSTANTS["QF_SEA_T_SETTLE"]
"""s at sea after which sea mode's three time constants are :data:`QF_SEA_SLOW` times longer."""
QF_SEA_SLOW = CONSTANTS["QF_SEA_SLOW"]
"""How much longer they are then (the bias has been learned; the waves are kept out)."""


def _hdt_inputs(hdt, n: int):
    if hdt is None:
        return None, None
    yaw, hdt_dt = (np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1)) for x in hdt)
    if yaw.shape != (n,) or hdt_dt.shape != (n,):
        raise ValueError(f"hdt: need (yaw_enu, dt) arrays of {n} samples (NaN yaw: no "
                         f"sentence before that step), got shapes {yaw.shape}, {hdt_dt.shape}")
    if np.any(np.isfinite(yaw) & ~(np.isfinite(hdt_dt) & (hdt_dt > 0))):
        raise ValueError("hdt: every sentence (finite yaw) needs a finite dt > 0 (s since the "
                         "previous one)")
    return yaw, hdt_dt


def _heading(q, b, yaw_enu: float, dt: float, starting: bool):
    """qf_heading with its integral term: ``(q, b)`` after one gyrocompass sentence (the one
    mirror of it: :func:`heading_step` is its quaternion)."""
    yaw_now = float(quat.to_zyx(q)[2])
    e = math.remainder(yaw_enu - yaw_now, 2 * math.pi)
    full = starting or not dt / QF_TAU_HDT < 1
    k = 1.0 if full else dt / QF_TAU_HDT
    if not full:        # b -= (k e / QF_SEA_TAU_HDT_I) R^T z: the bias about the vertical
        b = b - (k * e / QF_SEA_TAU_HDT_I) * quat.rotate(quat.conjugate(q), _Z)
    h = k * e / 2
    return quat.multiply(np.array([math.cos(h), 0.0, 0.0, math.sin(h)]), q), b


def run_hdt(gyr, acc_g, dt: float, hdt, *, sea: bool = True, return_all: bool = False,
            **params):
    """The firmware's ``H1`` loop through the host build of the C (``qf_run_hdt``).

    Parameters
    ----------
    gyr, acc_g : array (N, 3)
        rad/s and g, as for :func:`run` (no magnetometer: with ``H1`` it is not used).
    dt : float
        Step (s).
    hdt : (yaw_enu, dt_hdt), two arrays (N,)
        Before step ``k``, when ``yaw_enu[k]`` is finite, a gyrocompass sentence: ``qf_heading``
        towards that ENU yaw (rad, ``π/2 − heading``) with ``dt_hdt[k]`` s since the previous one.
    sea : bool
        Sea mode (``QF_SEA``, as the firmware with ``H1``); ``False``: the default mode.
    return_all, **params
        As for :func:`run`.
    """
    p = _params(params)
    g, a, _, d, dts = _inputs(gyr, acc_g, None, dt)
    if dts is not None:
        raise ValueError("run_hdt: dt must be one step (the firmware's 50 Hz loop)")
    yaw, hdt_dt = _hdt_inputs(hdt, g.shape[0])
    lib = library()
    q, bias, flags = _outputs(g.shape[0], return_all)
    n, ptr = g.shape[0], _dptr
    lib.qf_run_hdt.restype = ctypes.c_int
    rc = lib.qf_run_hdt(ctypes.byref(_Params(**p)), n, ptr(g), ptr(a), ctypes.c_double(float(d)),
                        ptr(yaw), ptr(hdt_dt), QF_SEA if sea else 0, ptr(q), ptr(bias),
                        _u8ptr(flags))
    if rc != 0:
        raise RuntimeError(f"qf_run_hdt returned {rc}")
    return (q, bias, flags) if return_all else q
