"""The prototype's hardware as data (§4.2, Tables 2–4; Figures 15, 16, 18, 20).

* Arduino UNO: the technical data of Table 2, the board's header layout, and which pin the
  firmware uses for what (:data:`UNO_PIN_USE`; servo pins 9–11 = PB1–PB3 driven by the Timer1
  ISR, I2C on A4/A5 = the TWI's SDA/SCL, the serial link on D0/D1 through the USB bridge).
* HS-422 servo: Table 3 and the command law the firmware implements (PROTOCOL.md, ``U``):
  joint θ → ``val = int θ`` clamped to [−90, 90] → servo position ``90 − val`` → pulse
  ``544 + (90 − val)·1856/180`` µs (integer division, the Arduino ``Servo.write``
  convention); and its inverse.
* GY-87: the two chips the firmware talks to (Table 4) with their I2C addresses, and the
  axes of the base frame their readings are taken in (the sketch uses the chips' axes as the
  base frame: x, y in the board plane, z normal to it; the HMC5883L's registers come in X, Z,
  Y order).

The servo law and the emulated GY-87 are read from ``firmware/hardware.json``, their one
definition; ``tools/hardware_facts.py`` generates the firmware's ``hw_facts.h`` and the browser
emulator's ``hw_facts.js`` from the same file (:data:`FACTS`).

Firmware: `servo_map.h`, `servo_timer1.cpp`, `hw_facts.h` (generated)
"""
from __future__ import annotations

import json
import math

import numpy as np

from thesis_lib.paths import FIRMWARE

HARDWARE_JSON = FIRMWARE / "hardware.json"
"""The one definition of the hardware facts shared by Python, C and JavaScript."""


def _load_facts() -> dict:
    try:
        data = json.loads(HARDWARE_JSON.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RuntimeError(f"{HARDWARE_JSON} is missing: the hardware facts are defined there")
    except json.JSONDecodeError as exc:
        raise RuntimeError(f"{HARDWARE_JSON}:{exc.lineno}:{exc.colno}: {exc.msg}") from None
    return {k: {kk: vv for kk, vv in v.items() if kk != "about"}
            for k, v in data.items() if k != "about"}


FACTS: dict[str, dict] = _load_facts()
"""``firmware/hardware.json`` by section (``servo``, ``gy87``, ``gy87_measured``), without its
``about`` texts."""
SERVO: dict = FACTS["servo"]
"""The HS-422 and its command law: pulse widths, joint limit, frame, deadband, speed, lag."""
MPU6050: dict = FACTS["mpu6050"]
"""The MPU6050's full-scale settings (datasheet tables, index FS_SEL / AFS_SEL 0..3) and the ones
the firmware configures (``fs_sel``, ``afs_sel``) and the thesis's recordings were made at
(``thesis_fs_sel``, ``thesis_afs_sel``)."""
FIRMWARE_GYRO_FULL_SCALE_DPS: float = float(MPU6050["gyro_full_scale_dps"][MPU6050["fs_sel"]])
"""The gyro range the firmware configures (GYRO_CONFIG FS_SEL), °/s: ±2000."""
FIRMWARE_ACC_FULL_SCALE_G: float = float(MPU6050["acc_full_scale_g"][MPU6050["afs_sel"]])
"""The accelerometer range the firmware configures (ACCEL_CONFIG AFS_SEL), g: ±8."""
ACC_WORD_SHIFT: int = MPU6050["afs_sel"] - MPU6050["thesis_afs_sel"]
"""A firmware accelerometer word times ``2**ACC_WORD_SHIFT`` is a count at the thesis's ±2 g."""
GYRO_WORD_SHIFT: int = MPU6050["fs_sel"] - MPU6050["thesis_fs_sel"]
"""A firmware gyro word times ``2**GYRO_WORD_SHIFT`` is a count at the thesis's ±250 °/s."""
GYRO_COUNTS_PER_RAD_S: float = (float(MPU6050["gyro_lsb_per_dps"][MPU6050["thesis_fs_sel"]])
                                * 180.0 / math.pi)
"""Gyro counts per rad/s at the thesis's ±250 °/s: the datasheet's 131 LSB/(°/s) × 180/π =
7505.7, what a real MPU6050 emits and what the firmware conditions with (``attitude.cpp``);
derived from the ``mpu6050`` sensitivity table, as ``tools/hardware_facts.py`` derives
``HW_GY87_GYRO_COUNTS_PER_RAD_S``. The sketch's ``G/2500`` is the thesis's erratum (3.0×)."""
GY87: dict = dict(FACTS["gy87"], gyro_counts_per_rad_s=GYRO_COUNTS_PER_RAD_S)
"""The emulated GY-87 (``firmware/twin/gy87.c``, ``web/src/gy87.js``): counts per unit,
offsets, field inclination, noise, gyro bias bound; ``gyro_counts_per_rad_s`` is the derived
:data:`GYRO_COUNTS_PER_RAD_S`."""
STANDARD_GRAVITY: float = float(FACTS["units"]["standard_gravity_m_s2"])
"""Standard gravity g_n, m/s² (exact, 3rd CGPM 1901): m/s² per g everywhere (``hardware.json``
section ``units``; the twin, the browser and the firmware's lever-arm compensation read it too)."""
GY87_MEASURED: dict = FACTS["gy87_measured"]
"""Noise and gyro bias of a real MPU6050 + HMC5883L at rest (sunsided data set 2)."""

__all__ = ["UNO_TABLE2", "UNO_SIZE_MM", "UNO_DIGITAL", "UNO_POWER", "UNO_ANALOG",
           "UNO_PIN_USE", "HS422_TABLE3", "SERVO_MIN_US", "SERVO_MAX_US", "servo_pulse_us",
           "servo_position_deg", "joint_from_width", "hs422_speed_dps", "GY87_CHIPS",
           "GY87_SIZE_MM", "FACTS", "SERVO", "GY87", "GY87_MEASURED", "HARDWARE_JSON",
           "SERVO_JOINT_LIMIT_DEG", "SERVO_DEADBAND_US", "SERVO_TAU_S", "MPU6050",
           "FIRMWARE_GYRO_FULL_SCALE_DPS", "FIRMWARE_ACC_FULL_SCALE_G", "ACC_WORD_SHIFT",
           "GYRO_WORD_SHIFT", "GYRO_COUNTS_PER_RAD_S", "STANDARD_GRAVITY", "thesis_counts",
           "mpu_words"]

UNO_TABLE2: dict[str, str] = {
    "Processor": "ATmega328P", "Input voltage": "7–12 V",
    "Digital I/O pins": "14 (6 with PWM)", "PWM digital I/O pins": "6",
    "DC current per I/O pin": "20 mA", "Flash memory": "32 KB", "SRAM": "2 KB",
    "EEPROM": "1 KB", "Clock speed": "16 MHz"}
"""Table 2 of the thesis (Arduino UNO technical data), translated."""
UNO_SIZE_MM = (68.6, 53.4)
"""Board outline, mm (Arduino UNO Rev3 reference design)."""
UNO_DIGITAL = [f"D{i}" for i in range(14)]
"""The digital header (D0…D13; PWM-capable: 3, 5, 6, 9, 10, 11)."""
UNO_POWER = ["IOREF", "RESET", "3.3V", "5V", "GND", "GND", "Vin"]
UNO_ANALOG = [f"A{i}" for i in range(6)]
UNO_PWM = (3, 5, 6, 9, 10, 11)
"""Digital pins with hardware PWM (marked ~ on the board)."""

UNO_PIN_USE: dict[str, str] = {
    "D0": "RX ← host (USB serial, 9600 8N1)",
    "D1": "TX → host (USB serial, 9600 8N1)",
    "D9": "servo 1 (θ1) pulse, PB1",
    "D10": "servo 2 (θ2) pulse, PB2",
    "D11": "servo 3 (θ3) pulse, PB3",
    "A4": "SDA (I2C to the GY-87, 100 kHz)",
    "A5": "SCL (I2C to the GY-87)",
    "5V": "GY-87 VCC",
    "GND": "GY-87 and servo ground",
}
"""What the firmware (``firmware/basecomp``) uses each pin for."""

HS422_TABLE3: dict[str, str] = {
    "Operating voltage": "4.8–6 V", "No-load speed": "0.21 s/60° (4.8 V), 0.16 s/60° (6 V)",
    "Torque": "3.3 kg·cm (4.8 V), 4.1 kg·cm (6 V)",
    "Current": "8 mA idle; 150 mA no load", "Travel": "180°, 1° resolution",
    "Frame": "50 Hz PWM (20 ms)"}
"""Table 3 of the thesis (HS-422 data) and §4.2.2's travel and resolution."""
SERVO_MIN_US: int = SERVO["min_us"]
SERVO_MAX_US: int = SERVO["max_us"]
"""Pulse widths of servo positions 0° and 180° (Arduino ``Servo`` defaults: 544, 2400 µs)."""
SERVO_JOINT_LIMIT_DEG: int = SERVO["joint_limit_deg"]
"""Joint angles are clamped to ±90° (the sketch's ``map(val, 90, −90, 0, 180)``)."""
SERVO_DEADBAND_US: float = SERVO["deadband_us"]
"""HS-422 datasheet deadband width, µs."""
SERVO_TAU_S: float = SERVO["tau_s"]
"""First-order lag of the emulated HS-422 (an assumption; the datasheet gives none)."""
_RANGE = SERVO["position_range_deg"]


def servo_pulse_us(theta_deg) -> np.ndarray:
    """Pulse width (µs, integer) the firmware sends for joint angles ``theta_deg``.

    ``val = trunc(θ)`` clamped to [−90, 90]; ``544 + floor((90 − val)·1856/180)``.
    """
    lim = SERVO_JOINT_LIMIT_DEG
    val = np.clip(np.trunc(np.asarray(theta_deg, dtype=float)), -lim, lim)
    return SERVO_MIN_US + np.floor((lim - val) * (SERVO_MAX_US - SERVO_MIN_US) / _RANGE)


def servo_position_deg(width_us) -> np.ndarray:
    """Servo horn position (0…180°) of a pulse width (the servo's own linear law)."""
    w = np.asarray(width_us, dtype=float)
    return (w - SERVO_MIN_US) * float(_RANGE) / (SERVO_MAX_US - SERVO_MIN_US)


def joint_from_width(width_us, min_us: float = SERVO_MIN_US, max_us: float = SERVO_MAX_US):
    """Joint angle (degrees) of a pulse width: servo position ``(w − 544)·180/1856``, joint
    ``90 − position`` (the sketch's ``map(val, 90, −90, 0, 180)``)."""
    w = np.asarray(width_us, dtype=float)
    return SERVO_JOINT_LIMIT_DEG - (w - min_us) * float(_RANGE) / (max_us - min_us)


def hs422_speed_dps(supply_v: float) -> float:
    """HS-422 operating speed (deg/s) at ``supply_v``: 60° in 0.21 s at 4.8 V, 0.16 s at 6.0 V
    (datasheet), linear in between; the harness's rule (``servo_model.c``)."""
    if not 4.8 <= supply_v <= 6.0:
        raise ValueError(f"supply_v must be in 4.8..6.0 V (the HS-422's range), got {supply_v!r}")
    lo, hi = SERVO["speed_s_per_60deg_at_4v8"], SERVO["speed_s_per_60deg_at_6v0"]
    return 60.0 / (lo + (supply_v - 4.8) * (hi - lo) / 1.2)


def _round_half_away(x: np.ndarray) -> np.ndarray:
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


def thesis_counts(acc_words, gyr_words) -> tuple[np.ndarray, np.ndarray]:
    """The firmware's MPU6050 words (``S`` rows, at its ±8 g / ±2000 °/s) as counts at the
    thesis's ±2 g / ±250 °/s, the counts of Eq 5.1's constants and of the calibration record:
    ``A = 2**ACC_WORD_SHIFT · a``, ``G = 2**GYRO_WORD_SHIFT · g`` (exact; ``attitude.cpp``).

    Returns int64 arrays of the inputs' shapes.
    """
    a = np.asarray(acc_words, dtype=np.int64) * (1 << ACC_WORD_SHIFT)
    g = np.asarray(gyr_words, dtype=np.int64) * (1 << GYRO_WORD_SHIFT)
    return a, g


def mpu_words(acc_counts, gyr_counts, fs_sel: int | None = None,
              afs_sel: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The words the emulated MPU6050 (``firmware/twin/gy87.c`` ``mpu_update``, ``web/src/gy87.js``)
    reads out at FS_SEL ``fs_sel`` / AFS_SEL ``afs_sel`` (default: the firmware's) for counts
    at the thesis's ranges: ``count / 2**sel`` rounded half away from zero, clipped to int16;
    a gyro count beyond the datasheet's full scale of the range (at
    :data:`GYRO_COUNTS_PER_RAD_S`, a real chip's 7505.7 counts per rad/s) reads as the full-scale word, as a real chip clips there.

    Returns int16 arrays of the inputs' shapes.
    """
    fs = MPU6050["fs_sel"] if fs_sel is None else int(fs_sel)
    afs = MPU6050["afs_sel"] if afs_sel is None else int(afs_sel)
    for name, v in (("fs_sel", fs), ("afs_sel", afs)):
        if not 0 <= v <= 3:
            raise ValueError(f"mpu_words: {name} must be 0..3 (GYRO_CONFIG/ACCEL_CONFIG bits 4:3), "
                             f"got {v!r}")
    a = np.clip(_round_half_away(np.asarray(acc_counts, dtype=float) / (1 << afs)), -32768, 32767)
    g = np.asarray(gyr_counts, dtype=float)
    lim = math.radians(MPU6050["gyro_full_scale_dps"][fs]) * GY87["gyro_counts_per_rad_s"]
    w = np.clip(_round_half_away(g / (1 << fs)), -32768, 32767)
    w = np.where(g > lim, 32767, np.where(g < -lim, -32768, w))
    return a.astype(np.int16), w.astype(np.int16)


GY87_SIZE_MM = (21.0, 16.0)
"""Board outline of a GY-87 module, mm (approximate)."""
GY87_CHIPS: dict[str, dict] = {
    "MPU6050": {"address": 0x68, "what": "3-axis accelerometer + 3-axis gyro, 16-bit ADC; "
                f"the firmware sets ±{FIRMWARE_ACC_FULL_SCALE_G:g} g, "
                f"±{FIRMWARE_GYRO_FULL_SCALE_DPS:g} °/s (the thesis: ±2 g, ±250 °/s)", "pos_mm": (6.0, 8.0), "size_mm": (4.0, 4.0),
                "order": ("x", "y", "z")},
    "HMC5883L": {"address": 0x1E, "what": "3-axis magnetometer ±1.3 Ga (gain 1370 LSB/Ga), "
                 "12-bit ADC", "pos_mm": (14.0, 8.0), "size_mm": (3.0, 3.0),
                 "order": ("x", "z", "y")},
}
"""The GY-87's chips on the firmware's bus (Table 4); ``order`` = register order of the axes."""

