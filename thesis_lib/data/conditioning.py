"""GY-87 signal conditioning (Eq 5.1): raw counts -> values, the constants, and calibration.

The thesis's Arduino sketch (Appendix C) turns the raw int16 counts of the MPU6050
(accelerometer, gyroscope) and HMC5883L (magnetometer) into conditioned values with
Eq 5.1, ``V_final = (V_adc - V_os) / gain``::

    AcX = (AX - 200) / 16400    AcY = (AY - 200) / 16500    AcZ = (AZ + 800) / 16600
    GyX = GX / 2500             GyY = GY / 2500             GyZ = GZ / 2500
    MgX = (MX + 390) / 354      MgY = (MY - 302) / 365      MgZ = (MZ + 302) / 348

A recording's header names the conditioning of its counts (:mod:`thesis_lib.data.recordings`), so
this module sits at the bottom of the data layer; the attitude computed from conditioned
values is :mod:`thesis_lib.sensors.attitude`. Calibration (how to get offset and gain): Table 5's
two-position procedure (:func:`table5_derived`, :func:`calibration_from_extremes`,
:func:`table5_rows`), the magnetometer's hard-iron sphere fit (:func:`fit_hard_iron`) and,
for a board's own calibration kept in its EEPROM (protocol 3, ``K``), the firmware's calibrated
conditioning (:class:`BoardCalibration`, :func:`condition_calibrated`), the ellipsoid fit of
hard and soft iron (:func:`fit_ellipsoid`, :func:`direction_coverage`) and the level-and-still
fit of gyro bias and accelerometer offsets (:func:`level_calibration`).

Which constants, and why
------------------------
Table 5 of the thesis (§5.2) disagrees with the sketch for the magnetometer: it lists
MgX ``V_os = -371``, gain 297 and MgY ``V_os = 305``, gain 310 (the sketch: -390/354 and
+302/365) and has no MgZ row at all. Table 5 is not even self-consistent: its own
``V_max``/``V_min`` columns give ``V_os = (V_max + V_min)/2`` and ``gain = (V_max - V_min)/2``,
i.e. MgX -371/297 (agrees) but MgY ``(615+5)/2 = 310`` and ``(615-5)/2 = 305`` -- offset and gain
are swapped in the printed MgY row. The accelerometer rows agree with the sketch to the
printed precision (16.6k/-16.2k -> 200/16.4k etc.).

:data:`SKETCH` (the default everywhere) uses the sketch's constants, because the sketch is the
code that ran on the prototype: every measured result of the thesis (figures 32-36, Table 6)
went through it, and it is the only source that conditions MgZ. :data:`TABLE5` holds the table's
values (MgY taken from its own V_max/V_min, MgZ from the sketch) so the difference can be shown.

Gyroscope units. ``G/2500`` is *not* a physical unit. ``mpu6050.initialize()`` of the I2Cdev
library leaves the MPU6050 at +-250 deg/s, 131 LSB/(deg/s), so ``G/2500`` equals 0.0524 times
the rate in deg/s; the true rate in rad/s is ``G/(131*180/pi) = G/7505.7``, so ``G/2500`` is
3.00 times the true rate in rad/s. The sketch feeds it straight into Kalman filters
whose angles come from ``atan2`` (radians) and whose ``DT`` is in seconds, i.e. it *treats*
``G/2500`` as rad/s; the gyro rate it integrates is 3.0x too large (see
:func:`sketch_gyro_scale_error`). This package's firmware does not repeat the erratum: it
divides by the datasheet's 7505.7 (:data:`FIRMWARE_COUNTS`, :data:`FIRMWARE_WORDS`), and the
emulated GY-87 counts what a real MPU6050 counts; the thesis's recordings keep :data:`SKETCH`.
The magnetometer gain is set to ``HMC5883L_GAIN_1370``
(1370 LSB/gauss, +-0.88 Ga); the sketch's per-axis gains of ~350 counts are the local Earth
field (~0.26 gauss) in counts, so ``Mg`` is a field normalised to about 1.

Other devices
-------------
:class:`Conditioning` is a frozen dataclass holding per-axis offset, gain and sign for the
three sensors plus the unit each conditioned value comes out in, so other constants can be
passed, e.g. :data:`SUNSIDED` for the sunsided MPU6050/HMC5883L recordings (16384 LSB/g,
131 LSB/(deg/s) -> rad/s, 1090 LSB/gauss -> gauss, and that data set's axis signs) and
:data:`MPU6050_DATASHEET` for a GY-87 in physical units.

Firmware: `attitude.cpp` (conditioning half), `config.h`
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from thesis_lib.core.hardware import GYRO_COUNTS_PER_RAD_S

__all__ = [
    "Conditioning", "SKETCH", "TABLE5", "TABLE5_PRINTED", "SUNSIDED", "MPU6050_DATASHEET",
    "FIRMWARE_WORDS", "FIRMWARE_COUNTS", "FIRMWARE_GYR_GAIN",
    "CONDITIONINGS", "get_conditioning", "condition", "condition_acc", "condition_gyr",
    "condition_mag", "counts_from_values", "as_n3", "sketch_gyro_scale_error", "fit_hard_iron",
    "table5_rows", "table5_derived", "calibration_from_extremes",
    "BoardCalibration", "THESIS_BOARD", "SKETCH_ACC_GAIN", "SKETCH_MAG_GAIN", "SKETCH_GYR_DIV",
    "condition_calibrated", "EllipsoidFit", "fit_ellipsoid", "CAPS", "direction_coverage",
    "level_calibration", "CalibrationError",
]

Vec3 = tuple[float, float, float]



@dataclass(frozen=True)
class Conditioning:
    """Per-axis conditioning of raw counts, Eq 5.1: ``value = sign * (counts - offset) / gain``.

    Parameters
    ----------
    name : str
        Short identifier written into recordings (``conditioning: sketch``).
    acc_offset, acc_gain, acc_sign : 3-tuples
        Accelerometer ``V_os`` (counts), gain (counts per output unit) and axis sign (+-1).
        The sign maps the device's axes onto the thesis's convention (specific force, +1 g on
        the up axis at rest, right-handed x-y-z).
    gyr_offset, gyr_gain, gyr_sign : 3-tuples
        Gyroscope, same meaning.
    mag_offset, mag_gain, mag_sign : 3-tuples
        Magnetometer, same meaning.
    acc_unit, gyr_unit, mag_unit : str
        Unit of the conditioned value (documentation; written into recordings).
    note : str
        Where the constants come from.
    """

    name: str
    acc_offset: Vec3 = (0.0, 0.0, 0.0)
    acc_gain: Vec3 = (1.0, 1.0, 1.0)
    acc_sign: Vec3 = (1.0, 1.0, 1.0)
    gyr_offset: Vec3 = (0.0, 0.0, 0.0)
    gyr_gain: Vec3 = (1.0, 1.0, 1.0)
    gyr_sign: Vec3 = (1.0, 1.0, 1.0)
    mag_offset: Vec3 = (0.0, 0.0, 0.0)
    mag_gain: Vec3 = (1.0, 1.0, 1.0)
    mag_sign: Vec3 = (1.0, 1.0, 1.0)
    acc_unit: str = "g"
    gyr_unit: str = "rad/s"
    mag_unit: str = "1"
    note: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        for key in ("acc", "gyr", "mag"):
            for part in ("offset", "gain", "sign"):
                val = tuple(float(v) for v in getattr(self, f"{key}_{part}"))
                if len(val) != 3 or not all(math.isfinite(v) for v in val):
                    raise ValueError(f"Conditioning {self.name!r}: {key}_{part} must be three "
                                     f"finite numbers, got {getattr(self, f'{key}_{part}')!r}")
                if part == "gain" and any(v == 0 for v in val):
                    raise ValueError(f"Conditioning {self.name!r}: {key}_gain has a zero")
                if part == "sign" and any(v not in (-1.0, 1.0) for v in val):
                    raise ValueError(f"Conditioning {self.name!r}: {key}_sign must be +-1")
                object.__setattr__(self, f"{key}_{part}", val)

    def arrays(self, sensor: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(offset, gain, sign)`` of ``sensor`` (``"acc"``, ``"gyr"``, ``"mag"``)."""
        if sensor not in ("acc", "gyr", "mag"):
            raise ValueError(f"sensor must be 'acc', 'gyr' or 'mag', got {sensor!r}")
        return tuple(np.asarray(getattr(self, f"{sensor}_{p}"), dtype=float)
                     for p in ("offset", "gain", "sign"))  # type: ignore[return-value]

    def to_json(self) -> str:
        """One-line JSON of every field (what a recording header stores)."""
        return json.dumps(asdict(self), separators=(",", ":"), ensure_ascii=True)

    @classmethod
    def from_json(cls, text: str) -> "Conditioning":
        """Inverse of :meth:`to_json`; raises ``ValueError`` naming the bad key."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"conditioning is neither a known name nor JSON: {exc}") from None
        if not isinstance(data, dict):
            raise ValueError("conditioning JSON must be an object")
        known = set(cls.__dataclass_fields__)
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"conditioning JSON has unknown keys {sorted(unknown)}")
        if "name" not in data:
            raise ValueError("conditioning JSON lacks 'name'")
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in data.items()})


_DEG = math.pi / 180.0

SKETCH = Conditioning(
    name="sketch",
    acc_offset=(200, 200, -800), acc_gain=(16400, 16500, 16600),
    gyr_offset=(0, 0, 0), gyr_gain=(2500, 2500, 2500),
    mag_offset=(-390, 302, -302), mag_gain=(354, 365, 348),
    acc_unit="g", gyr_unit="rad/s as the sketch treats it (really 3.00 x rad/s at +-250 deg/s)",
    mag_unit="local field = 1",
    note="Appendix C sketch of the thesis (AcX=(AX-200)/16400 ... MgZ=(MZ+302)/348)",
)
"""The sketch's constants (Appendix C), the default of the package."""

TABLE5_PRINTED = {
    "AcX": {"Vmax": 16600, "Vmin": -16200, "Vos": 200, "gain": 16400},
    "AcY": {"Vmax": 16700, "Vmin": -16300, "Vos": 200, "gain": 16500},
    "AcZ": {"Vmax": 15800, "Vmin": -17400, "Vos": -800, "gain": 16600},
    "MgX": {"Vmax": -74, "Vmin": -668, "Vos": -371, "gain": 297},
    "MgY": {"Vmax": 615, "Vmin": 5, "Vos": 305, "gain": 310},
}
"""Table 5 as printed (AcY's V_min is printed "-16.3", read as -16.3k)."""

TABLE5 = Conditioning(
    name="table5",
    acc_offset=(200, 200, -800), acc_gain=(16400, 16500, 16600),
    gyr_offset=(0, 0, 0), gyr_gain=(2500, 2500, 2500),
    mag_offset=(-371, 310, -302), mag_gain=(297, 305, 348),
    acc_unit="g", gyr_unit="rad/s as the sketch treats it", mag_unit="local field = 1",
    note="Table 5: MgX -371/297; MgY from its own Vmax/Vmin (310/305, the printed row swaps "
         "them); MgZ (no row in Table 5) and the gyro from the sketch",
)
"""Table 5's constants (MgY offset/gain from its V_max/V_min columns, MgZ from the sketch)."""

SUNSIDED = Conditioning(
    name="sunsided",
    acc_gain=(16384, 16384, 16384), acc_sign=(1, -1, -1),
    gyr_gain=(131 / _DEG,) * 3, gyr_sign=(-1, 1, 1),
    mag_gain=(1090, 1090, 1090), mag_sign=(-1, 1, 1),
    acc_unit="g", gyr_unit="rad/s", mag_unit="gauss",
    note="sunsided/sensor-fusion set 2 (MPU6050 +-2 g 16384 LSB/g, +-250 deg/s 131 LSB/(deg/s), "
         "HMC5883L 1090 LSB/gauss), mapped to x forward, y left, z up with specific force. "
         "acc sign (1,-1,-1): the files read -1 g on z with z up; gyr sign (-1,1,1): the gyro "
         "x sign is flipped (both as the data README says; the x and y turns confirm them). "
         "mag sign (-1,1,1): the raw field co-rotates with the raw accelerometer in the x and y "
         "turns (so the same pattern up to a global sign) and must point down (northern "
         "hemisphere). With these signs the z turn's heading runs opposite to the gyro z: the "
         "data set is not sign-consistent in one axis (notebook 04). No offsets "
         "(no calibration is given; see fit_hard_iron).",
)
"""Constants of the sunsided MPU6050/HMC5883L recordings (see ``thesis_lib.data.datasets``)."""

MPU6050_DATASHEET = Conditioning(
    name="mpu6050_datasheet",
    acc_gain=(16384, 16384, 16384),
    gyr_gain=(131 / _DEG,) * 3,
    mag_gain=(1370, 1370, 1370),
    acc_unit="g", gyr_unit="rad/s", mag_unit="gauss",
    note="Datasheet sensitivities of a GY-87 as the sketch configures it: MPU6050 +-2 g, "
         "+-250 deg/s; HMC5883L gain 1370 LSB/gauss; no offsets",
)
"""Physical units from the datasheets (no calibration offsets)."""

FIRMWARE_GYR_GAIN: float = GYRO_COUNTS_PER_RAD_S
"""The firmware's gyro gain, counts per rad/s at ±250 °/s: the MPU6050 datasheet's
131 LSB/(°/s) × 180/π = 7505.7 (``firmware/hardware.json``, :mod:`thesis_lib.core.hardware`)."""

FIRMWARE_COUNTS = Conditioning(
    name="firmware_counts",
    acc_offset=SKETCH.acc_offset, acc_gain=SKETCH.acc_gain,
    gyr_offset=(0, 0, 0), gyr_gain=(FIRMWARE_GYR_GAIN,) * 3,
    mag_offset=SKETCH.mag_offset, mag_gain=SKETCH.mag_gain,
    acc_unit=SKETCH.acc_unit, gyr_unit="rad/s", mag_unit=SKETCH.mag_unit,
    note="this package's firmware on counts at the thesis's ranges (+-2 g, +-250 deg/s): the "
         "sketch's Eq 5.1 for the accelerometer and magnetometer, the MPU6050 datasheet's "
         "131 LSB/(deg/s) = 7505.7 counts per rad/s for the gyro (firmware/hardware.json; "
         "the sketch's G/2500 is the thesis's erratum, 3.0x the true rate)",
)
"""The firmware's conditioning (``attitude_condition``) of counts at the thesis's ranges: the
sketch's constants except the gyro, which is the datasheet's :data:`FIRMWARE_GYR_GAIN` (rad/s).
The thesis's recordings keep :data:`SKETCH` (they are the prototype's)."""


def _firmware_conditioning() -> Conditioning:
    from thesis_lib.core.hardware import ACC_WORD_SHIFT, FIRMWARE_ACC_FULL_SCALE_G, \
        FIRMWARE_GYRO_FULL_SCALE_DPS, GYRO_WORD_SHIFT
    ka, kg = float(1 << ACC_WORD_SHIFT), float(1 << GYRO_WORD_SHIFT)
    c = FIRMWARE_COUNTS
    return Conditioning(
        name="firmware",
        acc_offset=tuple(v / ka for v in c.acc_offset),
        acc_gain=tuple(v / ka for v in c.acc_gain),
        gyr_offset=(0, 0, 0), gyr_gain=tuple(v / kg for v in c.gyr_gain),
        mag_offset=c.mag_offset, mag_gain=c.mag_gain,
        acc_unit=c.acc_unit, gyr_unit=c.gyr_unit, mag_unit=c.mag_unit,
        note=f"the firmware's conditioning (FIRMWARE_COUNTS) on the words of this package's "
             f"firmware (MPU6050 at +-{FIRMWARE_ACC_FULL_SCALE_G:g} g, "
             f"+-{FIRMWARE_GYRO_FULL_SCALE_DPS:g} deg/s, firmware/hardware.json): offsets and "
             f"gains / {ka:g} (accelerometer) and / {kg:g} (gyro), the same values as the "
             "firmware's words x 4 and x 8 through FIRMWARE_COUNTS",
    )


FIRMWARE_WORDS = _firmware_conditioning()
"""The firmware's conditioning on the words it streams (``S``) since it runs the MPU6050 at
±8 g and ±2000 °/s (gyro in rad/s, the datasheet's sensitivity): what
:meth:`thesis_lib.devices.prototype.Prototype.record` names its recordings' conditioning
(``firmware``)."""

CONDITIONINGS: dict[str, Conditioning] = {c.name: c for c in
                                          (SKETCH, TABLE5, SUNSIDED, MPU6050_DATASHEET,
                                           FIRMWARE_COUNTS, FIRMWARE_WORDS)}
"""Named conditionings; a recording header may name one instead of spelling out the JSON."""


def get_conditioning(spec: str | Conditioning) -> Conditioning:
    """Return a :class:`Conditioning` from a name in :data:`CONDITIONINGS`, JSON, or itself."""
    if isinstance(spec, Conditioning):
        return spec
    spec = spec.strip()
    if spec in CONDITIONINGS:
        return CONDITIONINGS[spec]
    if spec.startswith("{"):
        return Conditioning.from_json(spec)
    raise ValueError(f"unknown conditioning {spec!r}; known: {sorted(CONDITIONINGS)} or JSON")


def sketch_gyro_scale_error(lsb_per_dps: float = 131.0, divisor: float = 2500.0) -> float:
    """Ratio of the sketch's gyro value ``G/divisor`` to the true rate in rad/s.

    At +-250 deg/s (131 LSB/(deg/s)) the true rate is ``G / (131 * 180/pi) = G / 7505.7``
    rad/s, so the ratio is ``7505.7 / 2500 = 3.002``.
    """
    return lsb_per_dps / _DEG / divisor


def as_n3(x: Any, what: str) -> tuple[np.ndarray, bool]:
    """``x`` as a float (N, 3) array and whether it was a single 3-vector; ``ValueError``
    naming ``what`` on any other shape."""
    arr = np.asarray(x, dtype=float)
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{what} must be a 3-vector or an N x 3 array, got shape "
                         f"{np.shape(x)}")
    return arr, single


def _apply(counts: Any, c: Conditioning, sensor: str) -> np.ndarray:
    arr, single = as_n3(counts, f"{sensor} counts")
    off, gain, sign = c.arrays(sensor)
    out = sign * (arr - off) / gain
    return out[0] if single else out


def condition_acc(counts: Any, c: Conditioning = SKETCH) -> np.ndarray:
    """Eq 5.1 on accelerometer counts (N x 3 or 3) -> ``c.acc_unit`` (g for the sketch)."""
    return _apply(counts, c, "acc")


def condition_gyr(counts: Any, c: Conditioning = SKETCH) -> np.ndarray:
    """Eq 5.1 on gyroscope counts -> ``c.gyr_unit`` (the sketch: ``G/2500``, see module doc)."""
    return _apply(counts, c, "gyr")


def condition_mag(counts: Any, c: Conditioning = SKETCH) -> np.ndarray:
    """Eq 5.1 on magnetometer counts -> ``c.mag_unit`` (the sketch: local field ~ 1)."""
    return _apply(counts, c, "mag")


def condition(acc: Any, gyr: Any, mag: Any, c: Conditioning = SKETCH
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Condition all three sensors; returns ``(acc, gyr, mag)`` in ``c``'s units."""
    return condition_acc(acc, c), condition_gyr(gyr, c), condition_mag(mag, c)


def counts_from_values(values: Any, c: Conditioning, sensor: str, *, quantise: bool = True
                       ) -> np.ndarray:
    """Invert Eq 5.1: ``counts = offset + sign * value * gain``, rounded and clipped to int16.

    Used by :mod:`thesis_lib.data.synthetic` to produce raw counts through a conditioning.
    """
    arr, single = as_n3(values, f"{sensor} values")
    off, gain, sign = c.arrays(sensor)
    raw = off + sign * arr * gain
    if quantise:
        raw = np.clip(np.rint(raw), -32768, 32767).astype(np.int16)
    return raw[0] if single else raw


def fit_hard_iron(mag: Any) -> tuple[np.ndarray, float]:
    """Least-squares sphere fit ``|m - c| = r`` to magnetometer samples (N x 3, any unit).

    Solves the linear problem ``|m|^2 = 2 m.c + (r^2 - |c|^2)``; returns ``(c, r)``. The centre
    ``c`` is the hard-iron offset, usable as ``Conditioning.mag_offset`` (counts).
    """
    m, _ = as_n3(mag, "mag")
    if m.shape[0] < 4:
        raise ValueError("fit_hard_iron needs at least 4 samples")
    a = np.column_stack([2.0 * m, np.ones(m.shape[0])])
    sol, *_ = np.linalg.lstsq(a, (m * m).sum(axis=1), rcond=None)
    c = sol[:3]
    return c, float(np.sqrt(sol[3] + c @ c))


# --------------------------------------------------------------------------- Table 5

def table5_rows() -> list[dict[str, Any]]:
    """Table 5 as printed, the offset/gain its own V_max/V_min imply, and the sketch's values."""
    sketch = {"AcX": (SKETCH.acc_offset[0], SKETCH.acc_gain[0]),
              "AcY": (SKETCH.acc_offset[1], SKETCH.acc_gain[1]),
              "AcZ": (SKETCH.acc_offset[2], SKETCH.acc_gain[2]),
              "MgX": (SKETCH.mag_offset[0], SKETCH.mag_gain[0]),
              "MgY": (SKETCH.mag_offset[1], SKETCH.mag_gain[1]),
              "MgZ": (SKETCH.mag_offset[2], SKETCH.mag_gain[2])}
    rows = []
    for axis, (s_os, s_gain) in sketch.items():
        p = TABLE5_PRINTED.get(axis)
        row: dict[str, Any] = {"axis": axis}
        if p is None:
            row.update(Vmax=None, Vmin=None, Vos_printed=None, gain_printed=None,
                       Vos_from_range=None, gain_from_range=None)
        else:
            vos, gain = table5_derived(p["Vmax"], p["Vmin"])
            row.update(Vmax=p["Vmax"], Vmin=p["Vmin"], Vos_printed=p["Vos"],
                       gain_printed=p["gain"], Vos_from_range=vos, gain_from_range=gain)
        row.update(Vos_sketch=s_os, gain_sketch=s_gain)
        rows.append(row)
    return rows


def table5_derived(vmax: float, vmin: float) -> tuple[float, float]:
    """Offset and gain from a two-position calibration: ``((max+min)/2, (max-min)/2)``."""
    return (vmax + vmin) / 2.0, (vmax - vmin) / 2.0


def calibration_from_extremes(counts: Any, q: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Table 5's procedure on a recording that turns every axis through +-1 (g or field).

    ``V_max``/``V_min`` per axis are taken as the ``100 - q`` and ``q`` percentiles (robust to
    noise spikes; ``q = 0`` gives the raw extremes), then ``V_os = (V_max + V_min)/2`` and
    ``gain = (V_max - V_min)/2``. Returns ``(V_os, gain)``, each of shape (3,).
    """
    c, _ = as_n3(counts, "counts")
    vmax = np.percentile(c, 100 - q, axis=0)
    vmin = np.percentile(c, q, axis=0)
    return table5_derived(vmax, vmin)


# --------------------------------------------------------------------------- board calibration
SKETCH_ACC_GAIN = (16400.0, 16500.0, 16600.0)
"""The sketch's accelerometer gains (counts per g), Eq 5.1: the calibrated conditioning keeps
them and multiplies by a unitless scale."""
SKETCH_MAG_GAIN = (354.0, 365.0, 348.0)
"""The sketch's magnetometer gains (counts per field unit, the field normalised to about 1)."""
SKETCH_GYR_DIV = 2500.0
"""The sketch's gyro divisor (see :func:`sketch_gyro_scale_error`); the firmware divides by the
datasheet's :data:`FIRMWARE_GYR_GAIN` instead."""


class CalibrationError(ValueError):
    """A calibration record that cannot give a calibration (too few directions, a moving board)."""


@dataclass(frozen=True)
class BoardCalibration:
    """A board's calibration as the firmware keeps it (``firmware/basecomp/calib.h``, protocol 3).

    The firmware's conditioning (``attitude_condition_cal``, mirrored by
    :func:`condition_calibrated`)::

        Ac_i = acc_scale_i * ((A_i - acc_offset_i) / SKETCH_ACC_GAIN_i)       [g]
        Gy_i = (G_i - gyro_bias_i) / FIRMWARE_GYR_GAIN  (7505.7)                [rad/s]
        d_i  = (M_i - mag_offset_i) / SKETCH_MAG_GAIN_i,   Mg = soft_iron @ d [field ~ 1]

    The defaults are the thesis's (the sketch's Eq 5.1 constants): with them the result is
    :data:`FIRMWARE_COUNTS` bit for bit (the sketch's conditioning but for the gyro, which
    uses the datasheet's 131 LSB/(°/s), not the sketch's erratum ``G/2500``). The gyro bias
    stays in counts at the thesis's ±250 °/s. Offsets, bias and hard iron in counts; scales and the
    soft-iron matrix (row-major, 9 values) unitless; the lever arm in m (body frame, issue 19);
    heading source 0 magnetometer, 1 gyrocompass (issue 19).
    """

    acc_offset: Vec3 = (200.0, 200.0, -800.0)
    acc_scale: Vec3 = (1.0, 1.0, 1.0)
    gyro_bias: Vec3 = (0.0, 0.0, 0.0)
    mag_offset: Vec3 = (-390.0, 302.0, -302.0)
    soft_iron: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    lever_arm: Vec3 = (0.0, 0.0, 0.0)
    heading_source: int = 0

    def __post_init__(self) -> None:
        for name, n in (("acc_offset", 3), ("acc_scale", 3), ("gyro_bias", 3),
                        ("mag_offset", 3), ("soft_iron", 9), ("lever_arm", 3)):
            v = tuple(float(x) for x in np.asarray(getattr(self, name), dtype=float).reshape(-1))
            if len(v) != n or not all(math.isfinite(x) for x in v):
                raise ValueError(f"BoardCalibration.{name}: need {n} finite numbers, got "
                                 f"{getattr(self, name)!r}")
            object.__setattr__(self, name, v)
        if self.heading_source not in (0, 1):
            raise ValueError(f"BoardCalibration.heading_source: 0 or 1, got "
                             f"{self.heading_source!r}")

    @property
    def soft_matrix(self) -> np.ndarray:
        """The soft-iron matrix as a 3 x 3 array."""
        return np.array(self.soft_iron).reshape(3, 3)

    def replace(self, **changes: Any) -> "BoardCalibration":
        """A copy with some fields changed."""
        d = asdict(self)
        d.update(changes)
        return BoardCalibration(**d)

    def to_dict(self) -> dict[str, Any]:
        """The fields as JSON-ready lists and numbers."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "calibration") -> "BoardCalibration":
        """Read the fields of :meth:`to_dict` (other keys of a calibration file are ignored:
        ``format``, ``board``, ``quality``, ``notes``); ``where`` names the source in errors."""
        known = set(cls.__dataclass_fields__)
        extra = sorted(set(d) - known - {"format", "board", "quality", "notes"})
        if extra:
            raise ValueError(f"{where}: unknown calibration field(s) {extra}")
        try:
            return cls(**{k: d[k] for k in known if k in d})
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: {exc}") from None


THESIS_BOARD = BoardCalibration()
"""The thesis's calibration (the firmware's compiled-in values, flag ``CAL_DEFAULT``)."""


def condition_calibrated(raw: Any, cal: BoardCalibration = THESIS_BOARD) -> np.ndarray:
    """The firmware's calibrated conditioning of raw counts, in float32 as the AVR computes it.

    Parameters
    ----------
    raw : array (N, 9) or (9,)
        ``ax ay az gx gy gz mx my mz`` counts.
    cal : BoardCalibration

    Returns
    -------
    ndarray, float32, the same shape: ``AcX AcY AcZ GyX GyY GyZ MgX MgY MgZ`` — the same
    float32 operations in the same order as ``attitude_condition_cal``
    (``firmware/basecomp/attitude.cpp``), so the numbers agree bit for bit.
    """
    f = np.float32
    r = np.asarray(raw, dtype=f)
    single = r.ndim == 1
    r = np.atleast_2d(r)
    if r.shape[1] != 9:
        raise ValueError(f"condition_calibrated: raw needs 9 columns, got shape {r.shape}")
    out = np.empty_like(r)
    ag, mg = np.array(SKETCH_ACC_GAIN, f), np.array(SKETCH_MAG_GAIN, f)
    off, sc = np.array(cal.acc_offset, f), np.array(cal.acc_scale, f)
    out[:, 0:3] = sc * ((r[:, 0:3] - off) / ag)
    # times the float32 reciprocal, as attitude.cpp (its compiler folds 1.0f / GYRO_CPR)
    out[:, 3:6] = (r[:, 3:6] - np.array(cal.gyro_bias, f)) * (f(1.0) / f(FIRMWARE_GYR_GAIN))
    d = (r[:, 6:9] - np.array(cal.mag_offset, f)) / mg
    s = cal.soft_matrix.astype(f)
    for i in range(3):
        out[:, 6 + i] = s[i, 0] * d[:, 0] + s[i, 1] * d[:, 1] + s[i, 2] * d[:, 2]
    return out[0] if single else out


@dataclass(frozen=True)
class EllipsoidFit:
    """A magnetometer ellipsoid fit: ``|W (m - center)| = 1`` for the samples ``m``."""

    center: np.ndarray
    """Hard-iron offset, in the samples' unit (counts)."""
    W: np.ndarray
    """Symmetric positive-definite 3 x 3 correction (soft iron and scale), per sample unit."""
    residual_rms: float
    """RMS of ``|W (m - c)| - 1`` over the samples (the fit's quality, unitless)."""
    norm_spread: float
    """(max - min) / mean of the corrected norm ``|W (m - c)|`` (unitless)."""
    n: int
    """Number of samples."""

    def corrected(self, mag: Any) -> np.ndarray:
        """``W (m - center)`` for samples ``m`` (N x 3)."""
        return (np.asarray(mag, dtype=float) - self.center) @ self.W.T


def fit_ellipsoid(mag: Any) -> EllipsoidFit:
    """Least-squares ellipsoid fit of magnetometer samples (hard and soft iron).

    Fits the quadric ``x^T M x + 2 g.x = 1`` (nine unknowns, linear least squares) in coordinates
    centred and scaled by the samples' mean and spread (for conditioning), then
    ``center = -M^-1 g`` and ``W = sqrtm(M / (1 + center^T M center))``, the symmetric root (a
    rotation of the sensor axes cannot be seen in the field's norm: W leaves them as they are).

    Raises
    ------
    CalibrationError
        Fewer than 10 samples, or samples that do not lie on an ellipsoid (M not positive
        definite: too few directions, e.g. only turned about one axis).
    """
    m, _ = as_n3(mag, "mag")
    m = np.asarray(m, dtype=float)
    if m.shape[0] < 10:
        raise CalibrationError(f"fit_ellipsoid needs at least 10 samples, got {m.shape[0]}")
    mu = m.mean(axis=0)
    s = float(np.sqrt(((m - mu) ** 2).sum(axis=1).mean()))
    if not s > 0:
        raise CalibrationError("fit_ellipsoid: all samples are the same (the board did not move)")
    x = (m - mu) / s
    D = np.column_stack([x[:, 0] ** 2, x[:, 1] ** 2, x[:, 2] ** 2, 2 * x[:, 0] * x[:, 1],
                         2 * x[:, 0] * x[:, 2], 2 * x[:, 1] * x[:, 2], 2 * x[:, 0],
                         2 * x[:, 1], 2 * x[:, 2]])
    v, *_ = np.linalg.lstsq(D, np.ones(len(x)), rcond=None)
    M = np.array([[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]])
    g = v[6:9]
    try:
        c = -np.linalg.solve(M, g)
    except np.linalg.LinAlgError:
        raise CalibrationError("fit_ellipsoid: the samples do not determine an ellipsoid "
                               "(turn the board through more directions)") from None
    k = 1.0 + c @ M @ c
    w, V = np.linalg.eigh(M / k)
    if not (k > 0 and np.all(w > 0)):
        raise CalibrationError("fit_ellipsoid: the samples do not lie on an ellipsoid (turn the "
                               "board through every heading and tilt, slowly)")
    W = (V * np.sqrt(w)) @ V.T / s
    center = mu + s * c
    norms = np.linalg.norm((m - center) @ W.T, axis=1)
    return EllipsoidFit(center, W, float(np.sqrt(np.mean((norms - 1.0) ** 2))),
                        float((norms.max() - norms.min()) / norms.mean()), int(m.shape[0]))


CAPS = ("+x", "-x", "+y", "-y", "+z", "-z")
"""The six direction caps of :func:`direction_coverage` (board axis and sign)."""


def direction_coverage(directions: Any, min_fraction: float = 0.02
                       ) -> tuple[dict[str, float], list[str]]:
    """Which of the six directions (board axes ±x, ±y, ±z) a set of field directions covers.

    Each direction (N x 3, any length) counts for the axis and sign of its largest component.
    Returns the fraction in each cap and the caps holding less than ``min_fraction`` of the
    samples (the ones a calibration record is missing).
    """
    u, _ = as_n3(directions, "directions")
    u = np.asarray(u, dtype=float)
    k = np.argmax(np.abs(u), axis=1)
    idx = 2 * k + (u[np.arange(len(u)), k] < 0)
    frac = {cap: float(np.mean(idx == i)) for i, cap in enumerate(CAPS)}
    return frac, [cap for cap in CAPS if frac[cap] < min_fraction]


def level_calibration(acc: Any, gyr: Any, cal: BoardCalibration = THESIS_BOARD, *,
                      max_acc_std: float = 150.0, max_gyr_std: float = 40.0
                      ) -> BoardCalibration:
    """Gyro bias and accelerometer offsets from counts of a board lying level and still.

    The gyro bias is the mean gyro count; the accelerometer offsets make the level board read
    (0, 0, 1) g with the scales of ``cal`` kept (one position cannot give a scale):
    ``off_x = mean(A_x)``, ``off_y = mean(A_y)``, ``off_z = mean(A_z) - 16600 / scale_z``.

    Raises
    ------
    CalibrationError
        The board moved (a count's standard deviation above ``max_acc_std`` / ``max_gyr_std``),
        or it is not right side up (z reads less than half of 1 g).
    """
    a, _ = as_n3(acc, "acc")
    g, _ = as_n3(gyr, "gyr")
    a, g = np.asarray(a, float), np.asarray(g, float)
    if a.shape[0] < 5:
        raise CalibrationError(f"level calibration needs at least 5 samples, got {a.shape[0]}")
    sa, sg = a.std(axis=0), g.std(axis=0)
    if np.any(sa > max_acc_std) or np.any(sg > max_gyr_std):
        raise CalibrationError(f"the board moved during the level calibration (count standard "
                               f"deviations acc {np.round(sa, 1).tolist()}, gyro "
                               f"{np.round(sg, 1).tolist()}; limits {max_acc_std:g}, "
                               f"{max_gyr_std:g}): keep it still")
    ma, mg = a.mean(axis=0), g.mean(axis=0)
    if ma[2] < 0.5 * SKETCH_ACC_GAIN[2]:
        raise CalibrationError(f"the board is not lying level, right side up (z reads "
                               f"{ma[2]:.0f} counts, 1 g is about 16 400)")
    off = (float(ma[0]), float(ma[1]), float(ma[2] - SKETCH_ACC_GAIN[2] / cal.acc_scale[2]))
    return cal.replace(acc_offset=off, gyro_bias=tuple(float(v) for v in mg))
