"""Calibrate a board and keep the calibration on it: level (gyro bias, accelerometer offsets)
and magnetometer (hard and soft iron), written to the UNO's EEPROM and to a JSON file.

Two procedures, for the real board and for the emulated one alike::

    python -m thesis_lib.calibrate level --port /dev/ttyACM0          # board level and still
    python -m thesis_lib.calibrate magnetometer --port /dev/ttyACM0 --seconds 60

or from Python, :meth:`thesis_lib.devices.prototype.Prototype.calibrate_level` and
:meth:`~thesis_lib.devices.prototype.Prototype.calibrate_magnetometer`. Each reads the
calibration the firmware uses now (``K``, protocol 3), records raw counts (``S`` streaming),
fits the part it calibrates (the math: :func:`thesis_lib.data.conditioning.level_calibration`,
:func:`~thesis_lib.data.conditioning.fit_ellipsoid`), sends the result to the firmware and
stores it in the EEPROM record (``K8``; the board then uses it from every boot on, flag
``CAL_DEFAULT`` clear), and writes the whole calibration to a JSON file that notebooks load
with :func:`load_calibration`. The command line is :mod:`thesis_lib.devices.calibrate.cli`.

The magnetometer procedure refuses a record that does not cover enough directions (each of the
board's ±x, ±y, ±z axes must see the field along it for a part of the time) and says which are
missing; it prints the fit's residual and the spread of the corrected field norm. On the
emulated board it plays a slow tumbling motion (:func:`tumble_scenario`) while it records.

Firmware: `calib.cpp`, `attitude.cpp`, `protocol.cpp`
"""
from __future__ import annotations

import json
import math
import os
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from thesis_lib.core.hardware import thesis_counts
from thesis_lib.data.conditioning import (CAPS, SKETCH_MAG_GAIN, BoardCalibration,
                                          CalibrationError, EllipsoidFit, condition_calibrated,
                                          direction_coverage, fit_ellipsoid, level_calibration)

__all__ = ["RECORD_ADDR", "RECORD_LEN", "crc16_ccitt_false", "encode_record", "decode_record",
           "LevelResult", "MagnetometerResult", "calibrate_level", "calibrate_magnetometer",
           "tumble_scenario", "save_calibration", "load_calibration", "CalibrationError",
           "CAP_HINTS", "JSON_FORMAT"]

JSON_FORMAT = "basecomp-calibration 1"
"""The ``format`` of a calibration JSON file."""

CAP_HINTS = {
    "+x": "the board's x axis (the GY-87's arrow X) pointing along the field",
    "-x": "the x axis pointing against the field",
    "+y": "the y axis pointing along the field",
    "-y": "the y axis pointing against the field",
    "+z": "the board's z axis (up, out of the chips) along the field: tilt it nose-down / "
          "on its side",
    "-z": "the z axis against the field: turn the board over, upside down",
}
"""What each missing direction cap asks the user to do."""


@dataclass
class LevelResult:
    """The level calibration: the new calibration and the stillness it was measured with."""

    calibration: BoardCalibration
    acc_std: tuple[float, float, float]
    """Standard deviation of the accelerometer counts during the record."""
    gyr_std: tuple[float, float, float]
    """Standard deviation of the gyro counts during the record."""
    n: int
    json_path: Path | None

    def __str__(self) -> str:
        c = self.calibration
        return (f"level calibration from {self.n} samples: gyro bias "
                f"{np.round(c.gyro_bias, 1).tolist()} counts, accelerometer offsets "
                f"{np.round(c.acc_offset, 1).tolist()} counts (noise acc "
                f"{np.round(self.acc_std, 1).tolist()}, gyro {np.round(self.gyr_std, 1).tolist()})")


@dataclass
class MagnetometerResult:
    """The magnetometer calibration and its quality."""

    calibration: BoardCalibration
    fit: EllipsoidFit
    coverage: dict[str, float]
    """Fraction of the samples with the field along each board axis (``+x`` … ``-z``)."""
    norm_spread: float
    """(max - min) / mean of the field norm the firmware computes with the new calibration."""
    norm_spread_before: float
    """The same with the calibration the board had before."""
    n: int
    json_path: Path | None

    def __str__(self) -> str:
        c = self.calibration
        cov = " ".join(f"{k}:{100 * v:.0f}%" for k, v in self.coverage.items())
        return (f"magnetometer calibration from {self.n} samples (directions {cov}): hard iron "
                f"{np.round(c.mag_offset, 1).tolist()} counts; fit residual "
                f"{100 * self.fit.residual_rms:.2f} % rms; spread of the corrected field norm "
                f"{100 * self.norm_spread:.1f} % (before: {100 * self.norm_spread_before:.1f} %)")


# --------------------------------------------------------------------------- EEPROM record
RECORD_ADDR = 0x20
"""EEPROM address of the calibration record (``firmware/PROTOCOL.md`` "Calibration")."""
RECORD_LEN = 104
"""Its length: magic ``0xCA``, layout 1, 25 float32 (little-endian), CRC-16 (little-endian)."""


def crc16_ccitt_false(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF, no reflection, no final XOR)."""
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def record_floats(cal: BoardCalibration) -> list[float]:
    return [*cal.acc_offset, *cal.acc_scale, *cal.gyro_bias, *cal.mag_offset, *cal.soft_iron,
            *cal.lever_arm, float(cal.heading_source)]


def encode_record(cal: BoardCalibration) -> bytes:
    """The EEPROM record the firmware's ``K8`` writes for ``cal`` (``calib_encode``)."""
    body = bytes([0xCA, 1]) + struct.pack("<25f", *record_floats(cal))
    return body + struct.pack("<H", crc16_ccitt_false(body))


def decode_record(rec: bytes) -> BoardCalibration | None:
    """The calibration in an EEPROM record; None when it was never written (all 0xFF).

    Raises
    ------
    ValueError
        A corrupt record (length, magic, layout, CRC or a non-finite value), named.
    """
    rec = bytes(rec)
    if len(rec) != RECORD_LEN:
        raise ValueError(f"calibration record: {len(rec)} bytes, expected {RECORD_LEN}")
    if rec == b"\xff" * RECORD_LEN:
        return None
    if rec[0] != 0xCA or rec[1] != 1:
        raise ValueError(f"calibration record: magic/layout {rec[0]:#04x}/{rec[1]}, expected 0xca/1")
    crc = struct.unpack("<H", rec[-2:])[0]
    if crc != crc16_ccitt_false(rec[:-2]):
        raise ValueError(f"calibration record: CRC {crc:#06x}, computed "
                         f"{crc16_ccitt_false(rec[:-2]):#06x}")
    f = struct.unpack("<25f", rec[2:-2])
    if not all(math.isfinite(v) for v in f):
        raise ValueError("calibration record: a value is not finite")
    return BoardCalibration(acc_offset=f[0:3], acc_scale=f[3:6], gyro_bias=f[6:9],
                            mag_offset=f[9:12], soft_iron=f[12:21], lever_arm=f[21:24],
                            heading_source=int(f[24]))


# --------------------------------------------------------------------------- JSON
def save_calibration(path: str | os.PathLike, cal: BoardCalibration, *,
                     board: dict[str, str] | None = None,
                     quality: dict[str, Any] | None = None) -> Path:
    """Write ``cal`` (and where it came from, how good it is) to a JSON file."""
    d = {"format": JSON_FORMAT, **cal.to_dict()}
    if board:
        d["board"] = dict(board)
    if quality:
        d["quality"] = quality
    p = Path(path)
    p.write_text(json.dumps(d, indent=2) + "\n")
    return p


def load_calibration(path: str | os.PathLike) -> BoardCalibration:
    """Read a calibration JSON file written by :func:`save_calibration`.

    Raises
    ------
    ValueError
        Not a calibration file (names the file and what is wrong).
    """
    p = Path(path)
    try:
        d = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: not JSON ({exc})") from None
    if not isinstance(d, dict) or d.get("format") != JSON_FORMAT:
        raise ValueError(f"{p}: not a calibration file (format must be {JSON_FORMAT!r})")
    return BoardCalibration.from_dict(d, str(p))


def _save(proto, json_path, cal: BoardCalibration, quality: dict[str, Any]) -> Path | None:
    if json_path is None:
        return None
    board = {k: v for k, v in proto.identity.items() if k != "line"}
    board["port"] = str(proto.port)
    board["emulated"] = "yes" if proto.emulated else "no"
    return save_calibration(json_path, cal, board=board, quality=quality)


# --------------------------------------------------------------------------- procedures
def calibrate_level(proto, seconds: float = 4.0, json_path: str | os.PathLike | None = None, *,
                    store: bool = True) -> LevelResult:
    """Gyro bias and accelerometer offsets of a board lying level and still.

    Records ``seconds`` of raw counts at 10 Hz, fits them
    (:func:`thesis_lib.data.conditioning.level_calibration`, keeping the board's other fields),
    sends the result and (``store``) keeps it in the EEPROM; writes ``json_path`` if given.

    Raises
    ------
    CalibrationError
        The board moved or is not right side up (nothing is changed on the board).
    """
    if not seconds > 0:
        raise ValueError(f"calibrate_level: seconds must be > 0, got {seconds!r}")
    before = proto.read_calibration()
    rec = proto.record(seconds, hz=10)
    # the firmware's words (+-8 g, +-2000 deg/s) as the thesis-range counts the record is in
    acc, gyr = thesis_counts(rec.acc, rec.gyr)
    cal = level_calibration(acc, gyr, before)
    proto.write_calibration(cal, store=store)
    acc_std = tuple(float(v) for v in acc.std(axis=0))
    gyr_std = tuple(float(v) for v in gyr.std(axis=0))
    path = _save(proto, json_path, cal, {"level": {"samples": len(rec.t_us),
                                                   "acc_std_counts": acc_std,
                                                   "gyr_std_counts": gyr_std}})
    return LevelResult(cal, acc_std, gyr_std, len(rec.t_us), path)


def tumble_scenario(seconds: float, dt: float = 0.1) -> tuple[np.ndarray, ...]:
    """A slow tumbling motion for the magnetometer calibration (t in s; roll, pitch, yaw in rad).

    Yaw turns once around every 7 s, roll swings ±170° with an 11 s period and pitch ±80°
    with a 13 s period (incommensurate): from about 20 s on, the field of an inclination of
    −36° is seen along each board axis, both ways, for at least 10 % of the time. Rates stay
    below 100 °/s. Yaw is continuous (not wrapped: the twin interpolates each angle linearly).
    """
    t = np.arange(0.0, float(seconds) + dt, dt)
    roll = np.radians(170.0) * np.sin(2 * np.pi * t / 11.0)
    pitch = np.radians(80.0) * np.sin(2 * np.pi * t / 13.0 + 0.7)
    yaw = 2 * np.pi * t / 7.0
    return t, roll, pitch, yaw


def calibrate_magnetometer(proto, seconds: float = 60.0,
                           json_path: str | os.PathLike | None = None, *, store: bool = True,
                           tumble: bool | None = None, min_fraction: float = 0.02
                           ) -> MagnetometerResult:
    """Hard and soft iron of the magnetometer while the board turns through every direction.

    Records ``seconds`` of raw counts at 10 Hz (the rows with a fresh magnetometer sample),
    fits an ellipsoid (:func:`thesis_lib.data.conditioning.fit_ellipsoid`), checks that the
    corrected field directions cover each board axis both ways (at least ``min_fraction`` of
    the samples each), then sets the hard iron to the ellipsoid's centre and the soft-iron matrix
    to ``W · diag(354, 365, 348)`` (so that the firmware's conditioned field has norm 1), sends it
    and (``store``) keeps it in the EEPROM; writes ``json_path`` if given.

    ``tumble``: play :func:`tumble_scenario` on the emulated board while recording (default:
    yes for the emulated board; a real board must be turned by hand).

    Raises
    ------
    CalibrationError
        Too few directions (the message names the missing ones and what to do), or a record that
        is no ellipsoid. Nothing is changed on the board then.
    """
    if not seconds > 0:
        raise ValueError(f"calibrate_magnetometer: seconds must be > 0, got {seconds!r}")
    before = proto.read_calibration()
    if tumble is None:
        tumble = bool(proto.emulated)
    if tumble:
        if not proto.emulated:
            raise ValueError("calibrate_magnetometer: tumble=True needs the emulated board; turn "
                             "a real one by hand")
        t0 = proto.twin.attitude()[1:]
        proto.twin.play(*tumble_scenario(seconds + 2.0))
    try:
        rec = proto.record(seconds, hz=10)
    finally:
        if tumble:
            proto.twin.set_attitude(*t0)
    fresh = rec.mag_new.astype(bool) & np.all(rec.mag != -4096, axis=1)
    mag = rec.mag[fresh].astype(float)
    if len(mag) < 10:
        raise CalibrationError(f"only {len(mag)} fresh magnetometer samples in {seconds:g} s: "
                               f"is the magnetometer working (Q flags, self_test())?")

    def refuse_if_missing(directions: np.ndarray) -> dict[str, float]:
        cov, missing = direction_coverage(directions, min_fraction)
        if missing:
            raise CalibrationError(
                "the record does not cover enough directions: missing "
                + "; ".join(f"{c} ({100 * cov[c]:.0f}% of the samples): {CAP_HINTS[c]}"
                            for c in missing)
                + f". Turn the board slowly through every heading and tilt for {seconds:g} s "
                  f"again.")
        return cov

    # first around the axis-by-axis centre (Table 5's (max + min) / 2: defined even for a
    # record an ellipsoid cannot be fitted to, e.g. a flat turn), then around the fitted one
    refuse_if_missing(mag - (mag.max(axis=0) + mag.min(axis=0)) / 2.0)
    fit = fit_ellipsoid(mag)
    cov = refuse_if_missing(fit.corrected(mag))
    soft = fit.W @ np.diag(SKETCH_MAG_GAIN)
    cal = before.replace(mag_offset=tuple(float(v) for v in fit.center),
                         soft_iron=tuple(float(v) for v in soft.reshape(-1)))
    raw = np.column_stack([*thesis_counts(rec.acc, rec.gyr), rec.mag])[fresh]

    def spread(c: BoardCalibration) -> float:
        n = np.linalg.norm(condition_calibrated(raw, c)[:, 6:9].astype(float), axis=1)
        return float((n.max() - n.min()) / n.mean())

    proto.write_calibration(cal, store=store)
    res = MagnetometerResult(cal, fit, cov, spread(cal), spread(before), int(len(mag)), None)
    res.json_path = _save(proto, json_path, cal, {"magnetometer": {
        "samples": res.n, "fit_residual_rms": fit.residual_rms,
        "corrected_norm_spread": res.norm_spread, "norm_spread_before": res.norm_spread_before,
        "coverage": cov, "chip": getattr(proto, "magnetometer", "?")}})
    return res
