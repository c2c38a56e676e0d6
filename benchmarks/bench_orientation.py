"""Orientation estimators on BROAD (issue 13): accuracy of every estimator on every shipped
trial at 285.7 Hz and 47.6 Hz (the firmware's ~50 Hz), the onboard-to-VQF ratio targets, the
speed target, and the onboard estimator on the AVR (cycles on the real ELF in simavr, flash,
static SRAM, a BROAD replay through the emulated prototype).

Targets (issues 13, 19): onboard total RMSE <= 1.5 x VQF's on the median over trials and <= 2 x
on every trial, at both rates, also on the held-out trials (trial 15, fast translation up to
5.5 g, among the tuning trials since issue 19); ``estimate("onboard")`` on a 3-minute trial at
285.7 Hz at least as fast as VQF's compiled ``updateBatch`` in the same run; <= 48 000 cycles
per update for the estimator (emulated AVR, phase 6); flash and static SRAM within
firmware/Makefile's budget; the onboard estimate alone (servos perfect) keeping the 0.6 m dish's
beam >= 95 % of the time at sea state 6 with a 15 m mast (synthetic datasheet IMU). The range
rows show what the MPU6050's full-scale settings cost on
the fast trials (no target: they say which ranges the motion needs). Takes about 4 minutes
(the ahrs filters are pure Python).
"""
from __future__ import annotations

import re
import statistics
import subprocess
import time

import numpy as np

from thesis_lib.core import hardware
from thesis_lib.paths import FIRMWARE
from thesis_lib.studies import estimators as study
from thesis_lib.studies import qfilter_replay


def _accuracy_rows(rows: list[dict]) -> list[dict]:
    out = []
    for r in rows:
        out.append({"metric": f"{r['estimator']} total/heading/inclination RMSE",
                    "trial": r["trial"][:2], "rate": r["rate"], "split": r["split"],
                    "value": r["total"], "heading": r["heading"],
                    "inclination": r["inclination"], "unit": "deg", "target": "", "pass": ""})
    return out


def _ratio_rows(rows: list[dict]) -> list[dict]:
    out = []
    ratios = study.ratio_summary(rows)
    for r in ratios:
        out.append({"metric": "onboard / vqf total RMSE", "trial": r["trial"][:2],
                    "rate": study.DECIMATIONS[r["decimate"]], "split": r["split"],
                    "value": r["ratio"], "unit": "ratio", "target": "<= 2",
                    "pass": "PASS" if r["ratio"] <= 2.0 else "FAIL"})
    for d, label in study.DECIMATIONS.items():
        for split in ("all", "tune", "held-out"):
            sel = [r["ratio"] for r in ratios
                   if r["decimate"] == d and (split == "all" or r["split"] == split)]
            med, worst = statistics.median(sel), max(sel)
            out.append({"metric": "onboard / vqf, median over trials", "trial": split,
                        "rate": label, "split": split, "value": med, "unit": "ratio",
                        "target": "<= 1.5", "pass": "PASS" if med <= 1.5 else "FAIL"})
            out.append({"metric": "onboard / vqf, worst trial", "trial": split, "rate": label,
                        "split": split, "value": worst, "unit": "ratio", "target": "<= 2",
                        "pass": "PASS" if worst <= 2.0 else "FAIL"})
    return out


def _speed_rows() -> list[dict]:
    from vqf import VQF

    from thesis_lib.estimators.orientation import estimate

    data = study.trial_data("broad02", 1)          # 186 s at 285.7 Hz
    g, a, m = data.gyr, data.acc, data.mag

    def best(fn, k=5):
        ts = []
        for _ in range(k):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
        return min(ts)

    t_vqf = best(lambda: VQF(1 / data.rate_hz).updateBatch(g, a, m))
    t_onb = best(lambda: estimate("onboard", g, a, m, data.rate_hz))
    note = f"trial 02, {len(g)} samples ({len(g) / data.rate_hz:.0f} s), best of 5"
    return [{"metric": "vqf VQF.updateBatch (9D)", "trial": "02", "rate": "285.7 Hz",
             "value": t_vqf, "unit": "s", "target": "", "pass": "", "note": note},
            {"metric": 'estimate("onboard") (ctypes, C)', "trial": "02", "rate": "285.7 Hz",
             "value": t_onb, "unit": "s", "target": f"<= vqf ({t_vqf:.4f} s)",
             "pass": "PASS" if t_onb <= t_vqf else "FAIL", "note": note}]


def _avr_rows() -> list[dict]:
    out = subprocess.run(["make", "-s", "-C", str(FIRMWARE)], capture_output=True, text=True,
                         check=True).stdout
    m = re.search(r"flash (\d+) / (\d+) B .*static SRAM (\d+) / (\d+) B", out)
    flash, sram = int(m.group(1)), int(m.group(3))
    fbud, sbud = int(m.group(2)), int(m.group(4))        # firmware/Makefile's budget
    rows = [{"metric": "firmware flash (whole sketch)", "value": flash, "unit": "B",
             "target": f"<= {fbud}", "pass": "PASS" if flash <= fbud else "FAIL"},
            {"metric": "firmware static SRAM (whole sketch)", "value": sram, "unit": "B",
             "target": f"<= {sbud}", "pass": "PASS" if sram <= sbud else "FAIL"}]
    r = qfilter_replay.replay("broad02")
    prof = r.profile
    rows += [
        {"metric": "AVR cycles per loop, onboard estimator (phase 6), mean",
         "value": prof["per_phase_mean"].get("onboard"), "unit": "cycles", "target": "<= 48000",
         "pass": "PASS" if prof["per_phase_mean"].get("onboard", 1e9) <= 48000 else "FAIL",
         "note": "real ELF on simavr, BROAD 02 replayed, O1"},
        {"metric": "AVR cycles per loop, onboard estimator (phase 6), max",
         "value": prof["onboard_max"], "unit": "cycles", "target": "<= 48000",
         "pass": "PASS" if (prof["onboard_max"] or 1e9) <= 48000 else "FAIL"},
        {"metric": "AVR cycles per loop, quaternion -> roll/pitch/yaw for R/F (phase 7), mean",
         "value": prof["per_phase_mean"].get("onboard_angles"), "unit": "cycles", "target": "",
         "pass": "", "note": "reporting only, with O1"},
        {"metric": "AVR cycles per loop, thesis Kalman filters (phase 3), mean",
         "value": prof["per_phase_mean"].get("filters"), "unit": "cycles", "target": "",
         "pass": ""},
        {"metric": "BROAD 02 replayed on the emulated UNO: on-device total RMSE",
         "value": r.device["total"], "unit": "deg", "target": "", "pass": "",
         "note": f"{r.device['n']} polled reads in the movement phase, loop overruns "
                 f"{r.overruns}, acc/gyr/mag clipped {r.clipped['acc']:.3f}/"
                 f"{r.clipped['gyr']:.3f}/{r.clipped['mag']:.3f}"},
        {"metric": "BROAD 02, the same reads through the host build (Python)",
         "value": r.python["total"], "unit": "deg", "target": "", "pass": "",
         "note": f"device vs host estimate RMS {r.device_vs_python_deg:.3f} deg; the host's "
                 f"own estimate moves {r.python_shift_1ms_deg:.3f} deg RMS with every read 1 ms "
                 "later"},
    ]
    return rows


def _range_rows() -> list[dict]:
    """The onboard filter (47.6 Hz) on the fast trials clipped at MPU6050 full-scale settings:
    what each range costs in BROAD error."""
    rows = []
    for trial in ("07_undisturbed_fast_rotation_B", "15_undisturbed_fast_translation_A",
                  "24_disturbed_tapping_A"):
        for gyro, acc in ((250.0, 2.0), (500.0, 4.0), (2000.0, 8.0)):
            r = qfilter_replay.range_effect(trial, gyro, acc)
            ours = (gyro, acc) == (hardware.FIRMWARE_GYRO_FULL_SCALE_DPS,
                                   hardware.FIRMWARE_ACC_FULL_SCALE_G)
            rows.append({"metric": f"onboard total RMSE, MPU6050 at +-{gyro:.0f} deg/s, "
                                   f"+-{acc:.0f} g" + (" (the firmware's)" if ours else
                                                       " (the thesis's)" if gyro == 250 else ""),
                         "trial": trial[:2], "rate": "47.6 Hz",
                         "value": r["total"], "unit": "deg", "target": "", "pass": "",
                         "note": f"gyro clipped {r['gyro_clipped']:.3f}, acc clipped "
                                 f"{r['acc_clipped']:.3f} of the samples"})
    return rows


def _sea_rows() -> list[dict]:
    """The onboard estimate alone at sea (issue 19): sea state 6, the GY-87 15 m above the
    motion centre, datasheet sensors with a 1.4 °/s gyro bias, servos perfect (synthetic,
    seeded: studies.qfilter_sea); the 50 Hz loop and the HS-422 servos come on top
    (bench_sea's emulated rows)."""
    from thesis_lib.studies import qfilter_sea, sea_pointing

    motion = sea_pointing.motion_for(6, 2016)
    rows = []
    for comp, label in ((True, "lever arm compensated"), (False, "not compensated")):
        imu = qfilter_sea.sea_imu(motion, 320.0, compensated=comp, seed=6)
        r = qfilter_sea.pointing(imu)
        b = ", ".join(f"{x:.2f}" for x in r["bias_rms_dps"])
        rows.append({"metric": f"onboard estimate in beam, sea state 6, 15 m mast, {label}",
                     "value": 100 * r["in_beam"], "unit": "%", "target": ">= 95 %",
                     "pass": "PASS" if r["in_beam"] >= 0.95 else "FAIL",
                     "note": f"estimator only (servos perfect), 300 s after 20 s, RMS "
                             f"{r['rms_deg']:.2f} deg, gyro bias error RMS {b} deg/s "
                             "(1.4/-1.0/0.8 deg/s seeded), magnetometer heading, synthetic"})
    # (issue 19) the firmware's H1 path: 10 Hz HDT sentences into qf_heading, sea mode (QF_SEA)
    imu = qfilter_sea.sea_imu(motion, 320.0, compensated=True, heading="hdt", seed=6)
    r = qfilter_sea.pointing(imu)
    b = ", ".join(f"{x:.2f}" for x in r["bias_rms_dps"])
    rows.append({"metric": "onboard estimate in beam, sea state 6, 15 m mast, lever arm "
                           "compensated, gyrocompass (H1, sea mode)",
                 "value": 100 * r["in_beam"], "unit": "%", "target": ">= 95 %",
                 "pass": "PASS" if r["in_beam"] >= 0.95 else "FAIL",
                 "note": f"estimator only (servos perfect), 300 s after 20 s, RMS "
                         f"{r['rms_deg']:.2f} deg, gyro bias error RMS {b} deg/s, NMEA HDT "
                         "10 Hz 0.1 deg noise, synthetic"})
    return rows


def run() -> list[dict]:
    rows = study.comparison()
    out = (_accuracy_rows(rows) + _ratio_rows(rows) + _range_rows() + _speed_rows()
           + _avr_rows() + _sea_rows())
    for r in out:
        for k in ("trial", "rate", "split", "heading", "inclination", "note"):
            r.setdefault(k, "")
        if isinstance(r["value"], (float, np.floating)):
            r["value"] = float(r["value"])
    return out
