"""Seeded synthetic GY-87 recordings with known truth (labelled ``synthetic: yes``).

A prescribed base attitude ``(roll, pitch, yaw)(t)`` (ZYX, NWU world, Eq 3.3) is turned into
what an ideal GY-87 would sense -- specific force ``R^T [0, 0, 1] g`` (Eq 3.5, plus an optional
linear-acceleration disturbance), body angular rate from the Euler rates, the body field
``R^T B`` of Eq 3.8-3.9 -- then corrupted (white noise, gyro bias with a random walk) and
mapped to int16 counts by inverting the Eq 5.1 conditioning (default: the sketch's constants,
:data:`thesis_lib.data.conditioning.SKETCH`), rounded (quantisation) and clipped.

Gyro scale. With ``gyro_scale="conditioning"`` (default) the gyro counts invert the
conditioning too, so decoding with the same constants returns the true rate in rad/s (for the
sketch: 2500 counts per rad/s, which is not a real MPU6050 range). With ``"mpu6050"`` the gyro
counts are what a real MPU6050 at +-250 deg/s gives (131 LSB/(deg/s)); decoding them with the
sketch's ``G/2500`` then yields 3.0x the true rate, as on the thesis's prototype.

The noise defaults come from the real stationary MPU6050/HMC5883L recording (sunsided, see
``thesis_lib.data.datasets``): accelerometer 51/51/82 counts at 16384 LSB/g, gyroscope ~15 counts at
131 LSB/(deg/s), magnetometer ~1.6 counts, gyro bias +4.5/+0.05/+1.1 deg/s.

Run ``python -m thesis_lib.synthetic`` to regenerate the synthetic recordings in ``data/``
(seeded; byte-identical on the pinned environment).

Firmware: `firmware/twin/gy87.c` (the emulated sensor)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from thesis_lib.core.angles import zyx_matrices
from thesis_lib.core.hardware import GY87, GY87_MEASURED as _REAL
from thesis_lib.data.conditioning import SKETCH, Conditioning, counts_from_values
from thesis_lib.data.recordings import FORMAT, Recording, write_recording

__all__ = ["Motion", "static", "steps", "sinusoid", "case_ii", "figure33_motion", "combine",
           "SensorModel", "Truth", "SyntheticResult", "generate", "euler_rates_to_body",
           "write_truth", "make_data_files", "DEFAULT_SEED", "SYNTHETIC_FILES",
           "accel_from_tilt", "mag_from_attitude"]

DEFAULT_SEED = 2016
_DEG = math.pi / 180.0


# --------------------------------------------------------------------------- sensor model
# What an ideal GY-87 senses at an attitude (the forward model; the inverse, attitude from the
# readings, is thesis_lib.sensors.attitude).

def accel_from_tilt(roll: Any, pitch: Any, g: float = 1.0) -> np.ndarray:
    """Eq 3.5: specific force in the body frame, ``g [-sin b, sin r cos b, cos r cos b]``."""
    r, p = np.broadcast_arrays(np.asarray(roll, float), np.asarray(pitch, float))
    out = g * np.stack([-np.sin(p), np.sin(r) * np.cos(p), np.cos(r) * np.cos(p)], axis=-1)
    return out


def mag_from_attitude(roll: Any, pitch: Any, yaw: Any, field_world: Any = None,
                      *, inclination: float | None = None, strength: float = 1.0
                      ) -> np.ndarray:
    """Body-frame field ``R^T B_world`` (Eq 3.9).

    Parameters
    ----------
    roll, pitch, yaw : float or array_like (N,)
        ZYX attitude in rad (body -> NWU world).
    field_world : array_like (3,), optional
        The field in the NWU world frame. If omitted, Eq 3.8 ``|B| [cos d, 0, sin d]``.
    inclination : float, optional
        Eq 3.8's angle ``d`` in rad, measured **upwards** from the horizon (z is up): positive
        = field pointing up, as at the thesis's southern-hemisphere site. This is minus the
        geophysical inclination (positive down) that :class:`SensorModel`
        uses. Default 0.
    strength : float
        ``|B|`` for Eq 3.8.

    Returns
    -------
    ndarray, shape (3,) or (N, 3)
        The field in the body frame.
    """
    if field_world is None:
        d = 0.0 if inclination is None else inclination
        field_world = strength * np.array([math.cos(d), 0.0, math.sin(d)])
    r = zyx_matrices(roll=roll, pitch=pitch, yaw=yaw)
    return np.einsum("...ji,j->...i", r, np.asarray(field_world, dtype=float))


# --------------------------------------------------------------------------- motions

@dataclass(frozen=True)
class Motion:
    """A base attitude trajectory: ``motion(t) -> (N, 3)`` roll, pitch, yaw in rad.

    ``lin_acc(t) -> (N, 3)`` is an optional world-frame (NWU) linear acceleration in g that the
    accelerometer also senses (a disturbance), zero by default.
    """

    name: str
    angles: Callable[[np.ndarray], np.ndarray]
    lin_acc: Callable[[np.ndarray], np.ndarray] | None = None
    description: str = ""

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        out = np.asarray(self.angles(t), dtype=float)
        return np.broadcast_to(out, (t.size, 3)).copy()

    def rates(self, t, h: float = 1e-5) -> np.ndarray:
        """Euler-angle rates (central differences, step ``h`` s), (N, 3) rad/s."""
        t = np.asarray(t, dtype=float).reshape(-1)
        return (self(t + h) - self(t - h)) / (2 * h)

    def acceleration(self, t) -> np.ndarray:
        """World-frame linear acceleration in g, (N, 3)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        if self.lin_acc is None:
            return np.zeros((t.size, 3))
        return np.broadcast_to(np.asarray(self.lin_acc(t), float), (t.size, 3)).copy()


def static(roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0) -> Motion:
    """Constant attitude (rad)."""
    a = np.array([roll, pitch, yaw], dtype=float)
    return Motion("static", lambda t: np.tile(a, (t.size, 1)),
                  description=f"static roll={roll:.4g} pitch={pitch:.4g} yaw={yaw:.4g} rad")


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def steps(times: Sequence[float], attitudes: Sequence[Sequence[float]], ramp: float = 0.5,
          start: Sequence[float] = (0.0, 0.0, 0.0)) -> Motion:
    """Piecewise-constant attitude: at ``times[k]`` move to ``attitudes[k]`` (rad) over ``ramp`` s
    (smoothstep, so rates stay finite)."""
    times = np.asarray(times, float)
    targets = np.asarray(attitudes, float).reshape(-1, 3)
    if times.size != targets.shape[0]:
        raise ValueError("steps: times and attitudes must have the same length")
    if ramp <= 0:
        raise ValueError("steps: ramp must be > 0")
    s0 = np.asarray(start, float)

    def f(t):
        out = np.tile(s0, (t.size, 1))
        prev = s0
        for tk, ak in zip(times, targets):
            w = _smoothstep((t - tk) / ramp)[:, None]
            out = out + w * (ak - prev)
            prev = ak
        return out
    return Motion("steps", f, description=f"steps at {times.tolist()} s to "
                  f"{np.round(targets, 4).tolist()} rad, ramp {ramp} s")


def sinusoid(amplitude: Sequence[float], freq_hz: Sequence[float] | float,
             phase: Sequence[float] | float = 0.0, offset: Sequence[float] = (0, 0, 0)
             ) -> Motion:
    """``offset + amplitude * sin(2 pi f t + phase)`` per angle (rad, Hz)."""
    amp = np.broadcast_to(np.asarray(amplitude, float), (3,))
    f = np.broadcast_to(np.asarray(freq_hz, float), (3,))
    ph = np.broadcast_to(np.asarray(phase, float), (3,))
    off = np.asarray(offset, float)
    return Motion("sinusoid", lambda t: off + amp * np.sin(2 * np.pi * f * t[:, None] + ph),
                  description=f"sinusoid amp={amp.tolist()} rad f={f.tolist()} Hz "
                              f"phase={ph.tolist()}")


def case_ii(step_s: float = 1.0, amplitude: float = 0.5) -> Motion:
    """The base motion of Case II (Appendix B), ``k = t/step_s``: yaw ``0.5 sin(k pi/10)`` for
    0 <= k <= 20, then pitch for 20 <= k <= 40, then roll for 40 <= k <= 60, zero otherwise."""
    def f(t):
        k = t / step_s
        s = amplitude * np.sin(k * np.pi / 10)
        out = np.zeros((t.size, 3))
        out[:, 2] = np.where((k >= 0) & (k <= 20), s, 0.0)
        out[:, 1] = np.where((k > 20) & (k <= 40), s, 0.0)
        out[:, 0] = np.where((k > 40) & (k <= 60), s, 0.0)
        return out
    return Motion("case_ii", f, description=f"Appendix B Case II base motion, k = t/{step_s} s")


def figure33_motion(dt: float = 0.05, disturbance_iter: int = 350, roll_amp: float = 30 * _DEG,
                    jolt: float = 20 * _DEG, jolt_s: float = 0.25, knock_g: float = 0.6
                    ) -> Motion:
    """A roll manoeuvre with a brief disturbance, like the thesis's figure 33 (roll, Q too
    small, with gyro; "a brief disturbance" near iteration 350).

    The figure itself is lost, so the shape is assumed: rest 5 s; a smooth roll to
    ``+roll_amp``, back through ``-roll_amp`` to 0 (5-15 s); rest; at ``disturbance_iter * dt``
    a knock -- a raised-cosine roll jolt of ``jolt`` rad over ``jolt_s`` s together with a
    lateral (world y) acceleration pulse of ``knock_g`` g -- then rest. ``dt = 0.05`` s is the
    sketch's initial loop time.
    """
    t_d = disturbance_iter * dt

    def pulse(t):
        x = (t - t_d) / jolt_s
        return np.where((x >= 0) & (x <= 1), 0.5 * (1 - np.cos(2 * np.pi * x)), 0.0)

    def angles(t):
        out = np.zeros((t.size, 3))
        x = np.clip((t - 5.0) / 10.0, 0.0, 1.0)
        out[:, 0] = roll_amp * np.sin(2 * np.pi * x) * _smoothstep(np.minimum(x * 8, 1)) \
            * _smoothstep(np.minimum((1 - x) * 8, 1)) + jolt * pulse(t)
        return out

    def acc(t):
        out = np.zeros((t.size, 3))
        out[:, 1] = knock_g * np.sin(np.pi * np.clip((t - t_d) / jolt_s, 0, 1)) * \
            ((t >= t_d) & (t <= t_d + jolt_s))
        return out
    return Motion("figure33", angles, acc,
                  description=f"roll manoeuvre +-{roll_amp:.3g} rad 5-15 s; knock at "
                              f"{t_d:.3g} s (iteration {disturbance_iter} at dt={dt} s): roll "
                              f"jolt {jolt:.3g} rad over {jolt_s} s + {knock_g} g lateral")


def combine(*motions: Motion) -> Motion:
    """Sum of the angles (and accelerations) of several motions."""
    def angles(t):
        return sum(m(t) for m in motions)

    def acc(t):
        return sum(m.acceleration(t) for m in motions)
    return Motion("+".join(m.name for m in motions), angles, acc,
                  description=" + ".join(m.description for m in motions))


def euler_rates_to_body(angles: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """Body angular velocity from ZYX Euler angles and their rates, (N, 3) each.

    ``w = [g' - sin(b) a', cos(g) b' + sin(g) cos(b) a', -sin(g) b' + cos(g) cos(b) a']``
    (roll g, pitch b, yaw a).
    """
    g, b = angles[:, 0], angles[:, 1]
    dg, db, da = rates[:, 0], rates[:, 1], rates[:, 2]
    return np.column_stack([dg - np.sin(b) * da,
                            np.cos(g) * db + np.sin(g) * np.cos(b) * da,
                            -np.sin(g) * db + np.cos(g) * np.cos(b) * da])


# --------------------------------------------------------------------------- sensor model

@dataclass(frozen=True)
class SensorModel:
    """Noise and environment of the synthetic GY-87 (conditioned units: g, rad/s, field = 1).

    Attributes
    ----------
    acc_noise : 3-tuple, g
        White-noise std per axis (default: 51/51/82 counts at 16384 LSB/g, sunsided; the
        noise defaults are ``gy87_measured`` of ``firmware/hardware.json``).
    gyr_noise : 3-tuple, rad/s
        White-noise std (default 17/12/15 counts at 131 LSB/(deg/s)).
    mag_noise : 3-tuple, field units
        White-noise std relative to the field magnitude (default 1.6 counts / 350).
    gyro_bias : 3-tuple, rad/s
        Initial gyro bias (default +4.5/+0.05/+1.1 deg/s, sunsided).
    gyro_bias_rw : float, rad/s/sqrt(s)
        Random-walk intensity of the bias.
    inclination : float, rad
        Geomagnetic inclination (positive = field pointing down). Default: the emulated GY-87's
        (``firmware/hardware.json``, −36°: Juiz de Fora, approximate) -- illustrative.
    mag_rate_hz : float
        HMC5883L output rate (15 Hz default of the chip, 75 Hz max).
    gyro_scale : {"conditioning", "mpu6050"}
        See the module docstring.
    """

    acc_noise: tuple[float, float, float] = tuple(
        c / _REAL["acc_counts_per_g"] for c in _REAL["noise_acc_counts"])
    gyr_noise: tuple[float, float, float] = tuple(
        c / _REAL["gyro_counts_per_dps"] * _DEG for c in _REAL["noise_gyro_counts"])
    mag_noise: tuple[float, float, float] = (_REAL["noise_mag_counts_of_350"] / 350,) * 3
    gyro_bias: tuple[float, float, float] = tuple(b * _DEG for b in _REAL["gyro_bias_dps"])
    gyro_bias_rw: float = 1e-4
    inclination: float = GY87["field_inclination_deg"] * _DEG
    mag_rate_hz: float = 75.0
    gyro_scale: str = "conditioning"

    @property
    def field_world(self) -> np.ndarray:
        """Unit field in the NWU world (x north, z up): Eq 3.8 with delta = -inclination."""
        d = -self.inclination
        return np.array([math.cos(d), 0.0, math.sin(d)])


@dataclass
class Truth:
    """The known truth of a synthetic recording (rad, rad/s, g, field units)."""

    t: np.ndarray
    angles: np.ndarray
    omega_body: np.ndarray
    gyro_bias: np.ndarray
    acc: np.ndarray
    mag: np.ndarray

    @property
    def roll(self) -> np.ndarray:
        return self.angles[:, 0]

    @property
    def pitch(self) -> np.ndarray:
        return self.angles[:, 1]

    @property
    def yaw(self) -> np.ndarray:
        return self.angles[:, 2]


@dataclass
class SyntheticResult:
    """A synthetic recording and its truth."""

    recording: Recording
    truth: Truth
    conditioning: Conditioning
    model: SensorModel = field(default_factory=SensorModel)


def generate(motion: Motion, duration: float, rate_hz: float = 20.0, *,
             seed: int = DEFAULT_SEED, conditioning: Conditioning = SKETCH,
             model: SensorModel | None = None, noise: bool = True) -> SyntheticResult:
    """Simulate a GY-87 following ``motion`` for ``duration`` s at ``rate_hz``.

    Parameters
    ----------
    motion : Motion
        The base attitude (and optional linear acceleration) over time.
    duration, rate_hz : float
        Length (s) and IMU sample rate (Hz); the magnetometer runs at ``model.mag_rate_hz``.
    seed : int
        Seed of the noise and bias random walk (draws in a fixed order).
    conditioning : Conditioning
        Eq 5.1 constants inverted to make the counts (default: the sketch's).
    model : SensorModel, optional
        Noise, bias, field and gyro scale (default :class:`SensorModel`).
    noise : bool
        ``False`` gives the noiseless (only quantised) counts.

    Returns
    -------
    SyntheticResult
        The recording (header ``synthetic: yes`` with the seed, motion and model) and its truth.
    """
    model = model or SensorModel()
    if duration <= 0 or rate_hz <= 0:
        raise ValueError("duration and rate_hz must be > 0")
    if model.gyro_scale not in ("conditioning", "mpu6050"):
        raise ValueError(f"gyro_scale must be 'conditioning' or 'mpu6050', "
                         f"got {model.gyro_scale!r}")
    rng = np.random.default_rng(seed)
    n = int(round(duration * rate_hz))
    t = np.arange(n) / rate_hz
    ang = motion(t)
    omega = euler_rates_to_body(ang, motion.rates(t))
    r = zyx_matrices(roll=ang[:, 0], pitch=ang[:, 1], yaw=ang[:, 2])
    f_world = motion.acceleration(t) + np.array([0.0, 0.0, 1.0])
    acc = np.einsum("nji,nj->ni", r, f_world)
    # magnetometer on its own clock; each IMU row carries the latest sample
    n_mag = int(math.floor(duration * model.mag_rate_hz)) + 1
    t_mag = np.arange(n_mag) / model.mag_rate_hz
    ang_m = motion(t_mag)
    mag_m = mag_from_attitude(ang_m[:, 0], ang_m[:, 1], ang_m[:, 2], model.field_world)
    # draws in a fixed order: acc, gyr, bias walk, mag
    z_acc = rng.standard_normal((n, 3))
    z_gyr = rng.standard_normal((n, 3))
    z_bias = rng.standard_normal((n, 3))
    z_mag = rng.standard_normal((n_mag, 3))
    dt = 1.0 / rate_hz
    steps_ = np.vstack([np.zeros(3), z_bias[1:] * model.gyro_bias_rw * math.sqrt(dt)])
    bias = np.asarray(model.gyro_bias) + np.cumsum(steps_, axis=0)
    k = 1.0 if noise else 0.0
    acc_meas = acc + k * z_acc * np.asarray(model.acc_noise)
    gyr_meas = omega + bias + k * z_gyr * np.asarray(model.gyr_noise)
    mag_meas_m = mag_m + k * z_mag * np.asarray(model.mag_noise)
    if model.gyro_scale == "mpu6050":
        gyr_c = Conditioning(name="_gyro_mpu6050", gyr_gain=(_REAL["gyro_counts_per_dps"] / _DEG,) * 3)
        gyr_counts = counts_from_values(gyr_meas, gyr_c, "gyr")
    else:
        gyr_counts = counts_from_values(gyr_meas, conditioning, "gyr")
    acc_counts = counts_from_values(acc_meas, conditioning, "acc")
    mag_counts_m = counts_from_values(mag_meas_m, conditioning, "mag")
    idx = np.searchsorted(t_mag, t + 1e-12, side="right") - 1
    mag_counts = mag_counts_m[idx]
    mag_new = np.r_[True, idx[1:] != idx[:-1]]
    mag_true = mag_m[idx]
    md = {
        "format": FORMAT,
        "source": f"thesis_lib.data.synthetic.generate seed={seed} motion={motion.name}",
        "device": "synthetic GY-87 (MPU6050 + HMC5883L model)",
        "synthetic": "yes",
        "sample_rate_hz": f"{rate_hz:g}",
        "conditioning": conditioning.to_json() if conditioning.name not in ("sketch",)
        else "sketch",
        "motion": motion.description or motion.name,
        "acc_range": f"int16 counts; value = (counts - offset)/gain in {conditioning.acc_unit}",
        "gyr_range": ("int16 counts, 131 LSB/(deg/s) (+-250 deg/s)" if model.gyro_scale == "mpu6050"
                      else f"int16 counts; value = counts/gain in rad/s (gain "
                           f"{conditioning.gyr_gain[0]:g}: not a real MPU6050 range)"),
        "mag_range": f"int16 counts; value = (counts - offset)/gain in {conditioning.mag_unit}",
        "units": "t_us microseconds; counts; truth in <name>_truth.csv (rad, rad/s)",
        "gyro_scale": model.gyro_scale + (" (counts invert the conditioning)"
                                          if model.gyro_scale == "conditioning"
                                          else " (131 LSB/(deg/s), +-250 deg/s)"),
        "mag_rate_hz": f"{model.mag_rate_hz:g}",
        "noise": ("white: acc " + ",".join(f"{v:.3g}" for v in model.acc_noise) + " g; gyr "
                  + ",".join(f"{v:.3g}" for v in model.gyr_noise) + " rad/s; mag "
                  + ",".join(f"{v:.3g}" for v in model.mag_noise) + " field; gyro bias "
                  + ",".join(f"{v:.4g}" for v in model.gyro_bias) + " rad/s, random walk "
                  + f"{model.gyro_bias_rw:g} rad/s/sqrt(s)") if noise else "none (quantised only)",
        "inclination_deg": f"{model.inclination / _DEG:g}",
    }
    rec = Recording(metadata=md, t_us=np.rint(t * 1e6).astype(np.int64), acc=acc_counts,
                    gyr=gyr_counts, mag=mag_counts, mag_new=mag_new)
    truth = Truth(t=t, angles=ang, omega_body=omega, gyro_bias=bias, acc=acc, mag=mag_true)
    return SyntheticResult(recording=rec, truth=truth, conditioning=conditioning, model=model)


def write_truth(path: str | Path, truth: Truth, header: str = "") -> Path:
    """Write the truth as CSV (``t_s,roll,pitch,yaw,wx,wy,wz,bx,by,bz``, rad and rad/s)."""
    path = Path(path)
    cols = np.column_stack([truth.t, truth.angles, truth.omega_body, truth.gyro_bias])
    lines = [f"# {ln}" for ln in header.splitlines()] if header else []
    lines.append("t_s,roll,pitch,yaw,wx,wy,wz,bx,by,bz")
    lines += [",".join(f"{v:.9g}" for v in row) for row in cols]
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    return path


# --------------------------------------------------------------------------- data/ files

SYNTHETIC_FILES = {
    "synthetic_static": dict(motion=lambda: static(0.0, 0.0, 0.0), duration=60.0, rate_hz=20.0),
    "synthetic_steps": dict(motion=lambda: steps([5, 15, 25], [[0.2, 0, 0], [0.2, -0.3, 0],
                                                               [0, 0, 0.7]], ramp=0.5),
                            duration=35.0, rate_hz=20.0),
    "synthetic_sinusoids": dict(motion=lambda: sinusoid([0.3, 0.2, 0.5], [0.1, 0.15, 0.05]),
                                duration=40.0, rate_hz=20.0),
    "synthetic_figure33": dict(motion=lambda: figure33_motion(), duration=30.0, rate_hz=20.0),
}
"""The synthetic recordings in ``data/`` (seed :data:`DEFAULT_SEED`), 20 Hz like the sketch."""


def make_data_files(out_dir: str | Path | None = None, seed: int = DEFAULT_SEED) -> list[Path]:
    """Write ``<name>.csv`` (recording) and ``<name>_truth.csv`` for every
    :data:`SYNTHETIC_FILES` entry into ``out_dir`` (default ``data/``)."""
    from thesis_lib.paths import DATA
    out = Path(out_dir) if out_dir is not None else DATA
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for i, (name, spec) in enumerate(SYNTHETIC_FILES.items()):
        res = generate(spec["motion"](), spec["duration"], spec["rate_hz"], seed=seed + i)
        written.append(write_recording(out / f"{name}.csv", res.recording))
        written.append(write_truth(out / f"{name}_truth.csv", res.truth,
                                   header=f"SYNTHETIC truth of {name}.csv "
                                          f"(thesis_lib.data.synthetic, seed={seed + i}); rad, rad/s"))
    return written


if __name__ == "__main__":  # pragma: no cover
    for p in make_data_files():
        print(p)
