"""Notebook 11 (build your own): the parts, the board to use, the widget and the exercise checks.

The notebook brings up a prototype on the desk — or, by default, the emulated one — with the
library's own tools (:meth:`thesis_lib.devices.prototype.Prototype.self_test`,
:mod:`thesis_lib.devices.calibrate`, :func:`thesis_lib.studies.table6.table6_experiment`). This
module holds the parts list, picks the board (``THESIS_PORT``), computes the widget's readout
(:func:`heading_error_readout`: what a magnetometer's hard iron and unequal gains do to the
heading, before and after the ellipsoid fit; a plain function the tests call headless) and
checks the exercises. The checks say what is wrong, never the expected value.
"""
from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from thesis_lib.classroom import core
from thesis_lib.data.conditioning import fit_ellipsoid
from thesis_lib.devices.prototype import EMULATED, Prototype

__all__ = ["PARTS", "parts_rows", "board_port", "open_board", "heading_error_readout",
           "show_heading_error", "make_widget", "record_flat_turn", "RECORD_BYTES", "record_write_s",
           "qmc_to_hmc_factor", "check_record_write_time", "check_qmc_factor",
           "check_hard_iron"]

PARTS: tuple[dict[str, str], ...] = (
    {"part": "Arduino UNO R3", "qty": "1", "note": "ATmega328P at 16 MHz (Table 2); USB to the PC "
     "(power and the 9600-baud serial link). A clone with a CH340 works; an UNO R4 does not "
     "(another processor)"},
    {"part": "GY-87 module", "qty": "1", "note": "MPU6050 + HMC5883L (the thesis's) or, on most "
     "boards sold now, QMC5883L: the firmware detects either"},
    {"part": "HS-422 servo", "qty": "3", "note": "4.8–6 V (Table 3); joints θ1, θ2, θ3 on D9, "
     "D10, D11"},
    {"part": "servo supply 5–6 V, ≥ 2 A", "qty": "1", "note": "separate from the UNO: three "
     "HS-422 starting together brown out the UNO's USB 5 V (the board resets); join its − to "
     "the UNO's GND"},
    {"part": "wires, breadboard", "qty": "", "note": "4 to the GY-87 (VCC, GND, SDA, SCL), 3 "
     "signal wires, the servo power rail"},
)
"""What to buy (the thesis's prototype, §4.2)."""


def parts_rows() -> list[str]:
    """The parts list as printable lines."""
    return [f"{p['qty']:>3}  {p['part']:28s} {p['note']}" for p in PARTS]


def board_port() -> str:
    """The real board's serial port from the environment variable ``THESIS_PORT``, else
    ``"emulated"``."""
    return os.environ.get("THESIS_PORT", "").strip() or EMULATED


def open_board(seed: int = 1, **twin_options: Any) -> Prototype:
    """Open the board of :func:`board_port`: the real one (twin options ignored), or the
    emulated one in lockstep with ``twin_options`` (e.g. ``magnetometer="qmc5883l"``,
    ``sensors="clone"``: a board whose constants are not the thesis's)."""
    port = board_port()
    if port != EMULATED:
        return Prototype.open(port=port)
    return Prototype.open(port=EMULATED, lockstep=True, seed=seed, **twin_options)


def record_flat_turn(board: Prototype, seconds: float = 8.0) -> np.ndarray:
    """Magnetometer counts (N x 3) of the board lying level and turned once round in
    ``seconds``: the emulated board turns by itself, a real one is turned by hand (the cell
    says so). Only rows with a fresh magnetometer sample."""
    if board.emulated:
        t = np.arange(0.0, seconds + 1.0, 0.1)
        start = board.twin.attitude()[1:]
        board.twin.play(t, np.zeros_like(t), np.zeros_like(t), 2 * np.pi * t / seconds)
    else:
        print(f"turn the board, lying flat, slowly once round in {seconds:g} s ...")
    rec = board.record(seconds, hz=10)
    if board.emulated:
        board.twin.set_attitude(*start)
    return rec.mag[rec.mag_new.astype(bool)].astype(float)


# ------------------------------------------------------------------ widget
_INCLINATION = math.radians(-36.0)      # the emulated board's field (Juiz de Fora, roughly)


def _field_counts(yaw: np.ndarray, offset_xy: tuple[float, float], gain_ratio: float,
                  roll: np.ndarray | None = None, pitch: np.ndarray | None = None) -> np.ndarray:
    """Magnetometer counts of a board (gain 350 counts per field unit on x, ``gain_ratio`` times
    that on y) with hard iron ``offset_xy`` (counts), at the given attitudes (ZYX, rad)."""
    roll = np.zeros_like(yaw) if roll is None else roll
    pitch = np.zeros_like(yaw) if pitch is None else pitch
    m = np.array([math.cos(_INCLINATION), 0.0, -math.sin(_INCLINATION)])
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    # body = R^T m for R = Rz(yaw) Ry(pitch) Rx(roll) (the twin's convention)
    bx = cy * cp * m[0] - sp * m[2]
    by = (cy * sp * sr - sy * cr) * m[0] + cp * sr * m[2]
    bz = (cy * sp * cr + sy * sr) * m[0] + cp * cr * m[2]
    g = np.array([350.0, 350.0 * gain_ratio, 350.0])
    return np.column_stack([bx, by, bz]) * g + [offset_xy[0], offset_xy[1], 0.0]


def _level_heading(counts: np.ndarray) -> np.ndarray:
    """Heading of a level board from counts already centred and scaled (Eq 3.11 at zero tilt)."""
    return np.arctan2(-counts[:, 1], counts[:, 0])


def heading_error_readout(offset_x: float, offset_y: float, gain_ratio: float) -> dict[str, float]:
    """Largest heading error over a full turn of a level board (degrees): read with no
    correction (centre 0, equal gains assumed), and after an ellipsoid fit to a tumbling record
    of the same board (synthetic: a seeded tumble, 2 counts of noise)."""
    yaw = np.radians(np.arange(0.0, 360.0, 2.0))
    raw = _field_counts(yaw, (offset_x, offset_y), gain_ratio)
    err_raw = np.degrees(np.abs(np.angle(np.exp(1j * (_level_heading(raw) - yaw)))))
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 30.0, 0.1)
    rec = _field_counts(2 * np.pi * t / 7.0, (offset_x, offset_y), gain_ratio,
                        np.radians(170.0) * np.sin(2 * np.pi * t / 11.0),
                        np.radians(80.0) * np.sin(2 * np.pi * t / 13.0 + 0.7))
    fit = fit_ellipsoid(rec + rng.normal(0.0, 2.0, rec.shape))
    err_cal = np.degrees(np.abs(np.angle(np.exp(1j * (_level_heading(fit.corrected(raw)) - yaw)))))
    return {"uncorrected_max_deg": float(err_raw.max()),
            "calibrated_max_deg": float(err_cal.max()),
            "hard_iron_found": tuple(float(v) for v in fit.center)}


def show_heading_error(offset_x: float, offset_y: float, gain_ratio: float) -> dict[str, float]:
    """Print :func:`heading_error_readout` (the widget's view); returns it."""
    r = heading_error_readout(offset_x, offset_y, gain_ratio)
    print(f"heading error over a turn: uncorrected {r['uncorrected_max_deg']:6.1f}°, after the "
          f"ellipsoid fit {r['calibrated_max_deg']:5.2f}° (hard iron found "
          f"{np.round(r['hard_iron_found'][:2], 1).tolist()} counts)")
    return r


def make_widget():
    """``interact`` over a magnetometer's hard iron (x, y counts) and its y/x gain ratio."""
    import ipywidgets

    return core.build_interact(
        show_heading_error,
        offset_x=ipywidgets.FloatSlider(value=120.0, min=-400.0, max=400.0, step=10.0),
        offset_y=ipywidgets.FloatSlider(value=-80.0, min=-400.0, max=400.0, step=10.0),
        gain_ratio=ipywidgets.FloatSlider(value=1.15, min=0.7, max=1.3, step=0.01))


# ------------------------------------------------------------------ exercises
RECORD_BYTES = 2 + 25 * 4 + 2
"""The calibration record: magic and layout, 25 float32, the CRC-16 (PROTOCOL.md)."""


def record_write_s() -> float:
    """Seconds the firmware needs to write the calibration record: one byte per 20 ms loop."""
    return RECORD_BYTES * 0.020


def qmc_to_hmc_factor() -> float:
    """QMC5883L counts (±2 G: 12 000 LSB/G) to HMC5883L counts (gain 1370 LSB/Ga)."""
    return 1370.0 / 12000.0


@core.check("count the record's bytes (PROTOCOL.md 'Calibration record'), then one byte per loop",
            "magic + layout + 25 float32 + a 16-bit CRC, at one byte per 20 ms loop")
def check_record_write_time(answer) -> core.CheckResult:
    """Exercise 1: seconds to write the calibration record (``K8``)."""
    per_byte = record_write_s() / RECORD_BYTES
    return core.check_number(
        answer, record_write_s(), 0.021, "write time", unit=" s",
        mistakes=((RECORD_BYTES * 0.0034, "an EEPROM byte takes 3.4 ms, but the firmware "
                   "writes one byte per 20 ms loop iteration (it never waits)"),
                  (100 * per_byte, "the header (magic, layout) and the CRC are bytes too"),
                  (102 * per_byte, "the header (magic, layout) and the CRC are bytes too")))


@core.check("both chips' sensitivities are in counts per gauss: which way does the ratio go?",
            "divide the HMC5883L's counts per gauss (gain 1370) by the QMC5883L's at the ±2 G "
            "range the firmware sets (PROTOCOL.md 'Sensors')")
def check_qmc_factor(answer) -> core.CheckResult:
    """Exercise 2: the factor that turns QMC5883L counts into HMC5883L counts."""
    want = qmc_to_hmc_factor()
    return core.check_number(
        answer, want, 1e-3 * want, "factor", slips=(),
        mistakes=((1.0 / want, "upside down: a QMC count is a smaller field than an HMC count, "
                   "so the factor is below 1"),
                  (1370.0 / 3000.0, "that is the ±8 G range; the firmware sets ±2 G")))


@core.check("the centre of the circle the counts trace: (max + min) / 2 per axis")
def check_hard_iron(answer, mag_counts) -> core.CheckResult:
    """Exercise 3: the hard-iron offset (x, y counts) from a record of a level board turned once
    round; compared with the centre of a least-squares circle fit (2 % of the radius)."""
    try:
        v = np.asarray(answer, dtype=float).reshape(-1)[:2]
    except (TypeError, ValueError):
        return core.not_yet("hard iron", f"{answer!r} is not two numbers (x, y)")
    if v.size != 2 or not np.all(np.isfinite(v)):
        return core.not_yet("hard iron", f"{answer!r}: need two finite numbers (x, y)")
    m = np.asarray(mag_counts, dtype=float)[:, :2]
    a = np.column_stack([2 * m, np.ones(len(m))])
    sol, *_ = np.linalg.lstsq(a, (m * m).sum(axis=1), rcond=None)
    centre, radius = sol[:2], math.sqrt(sol[2] + sol[:2] @ sol[:2])
    tol = 0.02 * radius
    shown = f"hard iron = ({v[0]:.1f}, {v[1]:.1f}) counts"
    if np.all(np.abs(v - centre) <= tol):
        return core.right(shown)
    return core.not_yet(shown, core.diagnose_vector(v, centre, tol, ("x", "y"))
                        + " (off the centre of the circle the counts trace by more than 2 % of "
                        "its radius)")
