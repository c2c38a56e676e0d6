"""The firmware turns a real MPU6050's gyro words into the true rate, for both estimators.

The thesis's Appendix C sketch conditions the gyro as ``G/2500`` and calls it rad/s; a real
MPU6050 at ±250 °/s counts 131 LSB per °/s (datasheet PS-MPU-6000A Table 6.1), 7505.7 per
rad/s, so the sketch decodes 3.0× the true rate. The emulation once mirrored the sketch and hid
it. Here the words come from the datasheet's number written in this file (not from the package's
constant): a board at rest, then a known turn about z, fed row by row through the host build of
the firmware's own conditioning and estimators (``firmware/host/hostcheck``):

* the thesis's Kalman path (``estimator``): its yaw follows the true turn (a 3× gyro makes the
  prediction run ahead of the magnetometer by tens of degrees);
* the onboard quaternion filter O1 (``qfilter``) with the magnetometer flagged out during the
  turn, so its heading is the gyro's integral: the rotation angle equals the true 90°.

The same rows with the words ×3 (what the erratum does to the rate) must fail both checks:
the checks can fail.
"""
from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

from thesis_lib.sensors import attitude as sensors

GYRO_LSB_PER_DPS_FS0 = 131.0     # datasheet, FS_SEL 0 (±250 °/s)
FS_SEL_FIRMWARE = 3              # the firmware's ±2000 °/s: the word is the FS_SEL 0 count / 2**3
TURN_DPS, TURN_S, REST_S, DT_US = 90.0, 1.0, 1.0, 20_000



def _rows(gyro_factor: float = 1.0, mag_out_during_turn: bool = False):
    """Level board: rest, a turn about z at TURN_DPS for TURN_S, rest; t_us, 9 words, mag_ok."""
    n_rest, n_turn = int(REST_S * 1e6 / DT_US), int(TURN_S * 1e6 / DT_US)
    rate = np.r_[np.zeros(n_rest), np.full(n_turn, TURN_DPS), np.zeros(n_rest)]
    dt = DT_US * 1e-6
    # the read at step k follows the turn up to k (rate of row k applied over the step before it)
    yaw_deg = np.cumsum(rate) * dt
    n = len(rate)
    acc = sensors.counts_from_values(sensors.accel_from_tilt(np.zeros(n), np.zeros(n)),
                                     sensors.SKETCH, "acc", quantise=False)
    mag = sensors.counts_from_values(sensors.mag_from_attitude(np.zeros(n), np.zeros(n),
                                                               np.radians(yaw_deg),
                                                               inclination=-0.6),
                                     sensors.SKETCH, "mag")
    acc_w = np.rint(acc / 4.0)                       # ±8 g: the ±2 g count / 4
    gyr_w = np.zeros((n, 3))
    gyr_w[:, 2] = np.rint(gyro_factor * rate * GYRO_LSB_PER_DPS_FS0 / 2 ** FS_SEL_FIRMWARE)
    mag_ok = np.ones(n, dtype=int)
    if mag_out_during_turn:
        mag_ok[n_rest:] = 0
    t = 1_000_000 + DT_US * np.arange(n)
    words = np.column_stack([acc_w, gyr_w, np.rint(mag)]).astype(int)
    text = "".join(f"{tt} {' '.join(map(str, r))} {m}\n" for tt, r, m in zip(t, words, mag_ok))
    return text, yaw_deg, n_rest, n_turn


def _run(host, mode: str, text: str) -> np.ndarray:
    out = subprocess.run([str(host), mode], input=text.encode(), capture_output=True, check=True,
                         timeout=60).stdout.decode()
    return np.array([[float(v) for v in ln.split()] for ln in out.splitlines()])


def _turn_deg(yaw: np.ndarray, start: int) -> np.ndarray:
    return np.degrees(np.unwrap(yaw - yaw[start - 1]))


def _kalman_error(host, factor: float) -> float:
    text, yaw_true, n_rest, n_turn = _rows(factor)
    out = _run(host, "estimator", text)
    est = _turn_deg(out[:, 2], n_rest)
    return float(np.abs(est - (yaw_true - yaw_true[n_rest - 1]))[n_rest:].max())


def _onboard_turn(host, factor: float) -> float:
    text, _, n_rest, n_turn = _rows(factor, mag_out_during_turn=True)
    out = _run(host, "qfilter", text)
    return float(_turn_deg(out[:, 2], n_rest)[-1])


def test_thesis_kalman_yaw_follows_a_real_chips_turn(hostcheck):
    err = _kalman_error(hostcheck, 1.0)
    assert err < 1.0, f"Kalman yaw off the true turn by {err:.2f} deg"
    assert _kalman_error(hostcheck, 131 * 180 / math.pi / 2500) > 5.0   # the sketch's 3.0x: caught


def test_onboard_filter_turns_by_the_true_angle_on_a_real_chips_words(hostcheck):
    want = TURN_DPS * TURN_S
    got = _onboard_turn(hostcheck, 1.0)
    assert abs(abs(got) - want) < 1.0, f"onboard filter turned {got:.2f} deg, the board {want}"
    bad = _onboard_turn(hostcheck, 131 * 180 / math.pi / 2500)
    assert abs(abs(bad) - want) > 100.0                                 # 3.0x: 270 deg
