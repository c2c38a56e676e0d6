"""Numbers quoted in notebook 04's prose, recomputed (``<span id="claim-…">``, ``nbclaims``).

Independent references where there are any: Table 5's own V_max/V_min through Eq 5.1, the
MPU6050 datasheet sensitivity (131 LSB/(°/s)), and BROAD's optical motion capture.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from claim_rounding import assert_quoted

from thesis_lib.data import datasets
from thesis_lib.sensors import attitude as sensors
from thesis_lib.studies import acc_mag

NB = "04_tilt_heading"
UNDISTURBED = ("02", "05", "07", "11", "14")


def test_table5_mgy_swap() -> None:
    mgy = next(r for r in sensors.table5_rows() if r["axis"] == "MgY")
    # Eq 5.1 on the table's own extremes, computed here (not by the library)
    assert_quoted(mgy["Vos_printed"], NB, "mgy_vos_printed")
    assert_quoted(mgy["gain_printed"], NB, "mgy_gain_printed")
    assert_quoted((mgy["Vmax"] + mgy["Vmin"]) / 2, NB, "mgy_vos_range")
    assert_quoted((mgy["Vmax"] - mgy["Vmin"]) / 2, NB, "mgy_gain_range")


def test_table5_heading_ripple() -> None:
    turn = acc_mag.conditioning_yaw_error()
    assert turn["max_sketch_deg"] < 0.3            # the model round-trips with its own constants
    assert_quoted(turn["max_table5_deg"], NB, "table5_yaw_error")


def test_gyro_scale() -> None:
    assert_quoted((131.0 * 180 / math.pi) / 2500.0, NB, "gyro_scale")   # datasheet, by hand
    assert_quoted(sensors.sketch_gyro_scale_error(), NB, "gyro_scale")


@pytest.fixture(scope="module")
def broad_rows() -> dict:
    return {(r["trial"][:2], r["phase"]): r for r in acc_mag.broad_errors()}


def test_broad_rest(broad_rows: dict) -> None:
    rest = [r for (_, phase), r in broad_rows.items() if phase == "rest"]
    assert len(rest) == len(datasets.names("broad")) == 11
    tilt = max(max(r["roll_rms_deg"], r["pitch_rms_deg"]) for r in rest)
    assert_quoted(tilt, NB, "rest_tilt_max")
    yaw = np.median([broad_rows[(t, "rest")]["yaw_rms_deg"] for t in UNDISTURBED])
    assert_quoted(yaw, NB, "rest_yaw_undisturbed")


def test_broad_motion(broad_rows: dict) -> None:
    assert_quoted(broad_rows[("07", "motion")]["roll_rms_deg"], NB, "roll_07_motion")
    assert_quoted(broad_rows[("02", "motion")]["roll_rms_deg"], NB, "roll_02_motion")
    assert_quoted(broad_rows[("32", "motion")]["yaw_rms_deg"], NB, "yaw_32_motion")


def test_broad_gimbal_lock() -> None:
    name = "02_undisturbed_slow_rotation_B"
    assert_quoted(acc_mag.gimbal_fraction(name), NB, "gimbal_02_percent", scale=100)
    assert acc_mag.gimbal_fraction("11_undisturbed_slow_translation_B") == 0.0
    far = acc_mag.broad_errors_away_from_gimbal(name)
    assert_quoted(far["roll_rms_deg"], NB, "roll_02_far")
    # independent of the library's mask: the same RMS from the raw arrays
    tr = datasets.load_broad(name)
    est = sensors.broad_acc_mag_attitude(tr)
    keep = tr.movement & (np.abs(tr.pitch) <= math.radians(80)) & np.all(np.isfinite(tr.rpy), 1)
    err = np.angle(np.exp(1j * (est[keep, 0] - tr.rpy[keep, 0])))
    assert math.degrees(math.sqrt(np.mean(err ** 2))) == pytest.approx(far["roll_rms_deg"])
