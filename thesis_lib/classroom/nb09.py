"""Notebook 09 (the ship at sea): the sea-state widget and the exercises' checks.

Widget: sea state, wave direction and the ship's roll period → 120 s of generated roll and
pitch (synthetic, seeded) and what they do to an uncompensated dish; the numbers come from
:func:`sea_motion_numbers` (plain function, tested headless).

Exercises: the arm's yaw target from an azimuth and a declination (Table 6 convention), and the
3 dB beamwidth of a dish (70 λ/D).
"""
from __future__ import annotations

import numpy as np

from thesis_lib.core import satellite
from thesis_lib.data import sea
from thesis_lib.studies import sea_pointing
from thesis_lib.classroom import core

__all__ = ["full_run", "results_table", "PRECOMPUTED", "lever_arm_table", "lever_arm_numbers",
           "PRECOMPUTED_6DOF", "sea_motion_numbers", "sea_motion_view",
           "make_widget", "check_yaw_target", "check_beamwidth", "KIEL_AZ_DEG", "KIEL_DECL_DEG", "DISH2_D_M", "DISH2_F_HZ"]

KIEL_AZ_DEG = 168.887
"""Azimuth from Kiel (54.32° N, 10.14° E) to a satellite at 19.2° E (ECOSYSTEM_FACTS)."""
KIEL_DECL_DEG = 4.28
"""WMM2025 declination at Kiel, 2026.0, ° east."""
DISH2_D_M, DISH2_F_HZ = 0.9, 11.7e9
"""The dish of exercise 2: 0.9 m at 11.7 GHz."""

@core.check("clockwise from magnetic north first (A_z − D), then flip the sign: the thesis's "
            "y axis points west",
            "A compass reads clockwise from magnetic north; an east declination D means "
            "magnetic north lies D east of true north.",
            "The thesis's yaw is counter-clockwise seen from above (z up, y west); any angle "
            "equal modulo 360° is the same pointing.")
def check_yaw_target(answer) -> core.CheckResult:
    """Exercise 1: Yaw_e (degrees) for A_z = 168.887°, D = +4.28°; compared modulo 360°."""
    exp = satellite.wrap_deg(KIEL_DECL_DEG - KIEL_AZ_DEG)
    return core.check_number(answer, exp, 0.05, "Yaw_e",
                             "the azimuth from magnetic north is A_z − D, clockwise; the thesis's "
                             "yaw turns the other way, so Yaw_e = D − A_z, wrapped to ±180°",
                             unit="°", period=360.0, slips=(),
                             mistakes=[(-exp, "that is clockwise from magnetic north; the "
                                              "thesis's yaw turns the other way"),
                                       (-KIEL_AZ_DEG, "that is from true north: the "
                                                      "magnetometer sees magnetic north"),
                                       (KIEL_AZ_DEG, "that is the true azimuth, clockwise: the "
                                                     "arm's yaw is from magnetic north, "
                                                     "counter-clockwise"),
                                       (-(KIEL_AZ_DEG + KIEL_DECL_DEG), "the declination's "
                                        "sign: east declination moves magnetic north east"),
                                       (KIEL_AZ_DEG + KIEL_DECL_DEG, "the declination's sign, "
                                        "and the yaw's direction")])


@core.check("λ = c / f metres, then θ3dB ≈ 70 λ / D degrees",
            "c = 299792458 m/s; f in Hz (11.7 GHz = 11.7e9 Hz); D in metres.",
            "The 70 λ/D rule gives degrees directly: no conversion from radians.")
def check_beamwidth(answer) -> core.CheckResult:
    """Exercise 2: θ3dB (degrees) of a 0.9 m dish at 11.7 GHz."""
    exp = sea_pointing.beamwidth_deg(DISH2_D_M, DISH2_F_HZ)
    lam = 299792458.0 / DISH2_F_HZ
    return core.check_number(answer, exp, 0.01, "θ3dB",
                             "λ = c/f = 0.02562 m and θ3dB ≈ 70 λ/D degrees", unit="°",
                             mistakes=[(2.9, "that is the 0.6 m dish at 12 GHz of the text"),
                                       (lam / DISH2_D_M, "that is λ/D without the factor 70"),
                                       (70 * DISH2_D_M / lam, "the ratio is upside down: "
                                                              "λ over D")])


def sea_motion_numbers(sea_state: int = 4, waves_from_deg: float = 60.0,
                       roll_period_s: float = 6.7, seed: int = 2016,
                       duration_s: float = 120.0) -> dict:
    """Roll/pitch statistics of a generated sea and the uncompensated dish's error.

    Returns
    -------
    dict
        ``hs_m``, ``tp_s``, ``roll_rms_deg``, ``roll_max_deg``, ``pitch_rms_deg``,
        ``none_rms_deg`` (pointing error with fixed joints), ``none_in_beam``, and the arrays
        ``t``, ``attitude`` (rad) for the view.
    """
    m = sea.for_sea_state(int(sea_state), seed=seed, heading_to_waves_deg=waves_from_deg,
                          vessel=sea.Vessel(roll_period_s=roll_period_s))
    t = np.arange(0.0, duration_s, 0.1)
    att = m.attitude(t)
    run = sea_pointing.run_none(m, sea_pointing.ship_target(), duration_s)
    s = sea_pointing.summarize(run)
    return {"hs_m": m.hs_m, "tp_s": m.tp_s,
            "roll_rms_deg": float(np.degrees(att[:, 0].std())),
            "roll_max_deg": float(np.degrees(np.abs(att[:, 0]).max())),
            "pitch_rms_deg": float(np.degrees(att[:, 1].std())),
            "none_rms_deg": s["rms_deg"], "none_in_beam": s["in_beam"],
            "t": t, "attitude": att}


def sea_motion_view(sea_state: int = 4, waves_from_deg: float = 60.0,
                    roll_period_s: float = 6.7) -> core.Readout:
    """Widget view: draw roll and pitch; return the numbers of :func:`sea_motion_numbers`."""
    import matplotlib.pyplot as plt

    out = sea_motion_numbers(sea_state, waves_from_deg, roll_period_s)
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(out["t"], np.degrees(out["attitude"][:, 0]), label="roll")
    ax.plot(out["t"], np.degrees(out["attitude"][:, 1]), label="pitch")
    ax.set(xlabel="t (s)", ylabel="°", title=f"sea state {sea_state} (Hs {out['hs_m']} m, "
           f"Tp {out['tp_s']} s): uncompensated error RMS {out['none_rms_deg']:.1f}°")
    ax.legend(loc="upper right")
    core.close_figure(fig)
    return core.Readout({k: v for k, v in out.items() if k not in ("t", "attitude")})


def make_widget():
    """``interact`` over sea state (2–6), wave direction (0–180° off the bow), roll period."""
    from ipywidgets import FloatSlider, IntSlider

    return core.build_interact(
        sea_motion_view, sea_state=IntSlider(value=4, min=2, max=6),
        waves_from_deg=FloatSlider(value=60.0, min=0.0, max=180.0, step=15.0),
        roll_period_s=FloatSlider(value=6.7, min=4.0, max=12.0, step=0.1))


def full_run() -> bool:
    """The notebook's full-run switch (``nbsetup.FULL_RUN``; ``THESIS_FULL_RUN=1``)."""
    import os

    from thesis_lib import nbsetup

    if hasattr(nbsetup, "FULL_RUN"):
        return bool(nbsetup.FULL_RUN)
    return os.environ.get("THESIS_FULL_RUN", "").strip().lower() in ("1", "true", "yes", "on")


PRECOMPUTED = "sea_pointing.csv"
"""``data/sea_pointing.csv``: the full table (600 s per run), made by
``python -m thesis_lib.studies.sea_pointing --out data/sea_pointing.csv`` (synthetic: seeded
ship motion through the lockstep emulated prototype)."""


REST_CASES = (2, 3, 4, 5, 6)
"""Issue 12's table: sea states 2–6, the sensors at rest on the attitude (no lever arm)."""


def results_table(full: bool) -> tuple[list[dict], str]:
    """Issue 12's table (the sensors feel gravity only): run now (``full``: ~15 min in
    lockstep, writes ``figures/sea_pointing_rest.csv``) or read the precomputed
    ``data/sea_pointing.csv``."""
    from thesis_lib.paths import DATA, figure_path

    if full:
        rows = sea_pointing.study(REST_CASES, sea_pointing.STRATEGIES, heights=(None,),
                                  estimators=("thesis",))
        return rows, str(sea_pointing.write_csv(rows, figure_path("sea_pointing_rest", "csv")))
    return sea_pointing.read_csv(DATA / PRECOMPUTED), f"data/{PRECOMPUTED} (precomputed)"


PRECOMPUTED_6DOF = "sea_pointing_6dof.csv"
"""``data/sea_pointing_6dof.csv``: the six-degree-of-freedom table as committed (its ``#`` lines
say which rows and how long: a *partial* table when the full one was too long to make)."""
FULL_6DOF_DURATION_S = 40.0
"""Seconds per run of the full six-degree-of-freedom table (72 emulated runs and 4 ``none``,
2 processes; after :data:`FULL_6DOF_SETTLE_S` of settling): short, so that ``make
reproduce`` stays within its time (sea state 6's 12 s waves give ~3 periods per run: treat
the percentages as ±10 points)."""
FULL_6DOF_SETTLE_S = 30.0
"""Seconds of settling before each run's statistics in the full six-degree-of-freedom table:
the start-up of a stabilised antenna. The onboard filter's sea mode learns the gyro bias from a
cold start on a moving ship and switches to its slow time constants after ``QF_SEA_T_SETTLE``
(30 s, ``firmware/basecomp/qfilter.h``); with 10 s the sea-state-6 rows measure that
transient (90 % in the beam at 15 m with the gyrocompass, against 100 % after 30 s)."""


def lever_arm_table(full: bool) -> tuple[list[dict], str]:
    """The lever-arm table (sea states 2, 4, 6 and the envelope × mount heights 0, 5, 15 m ×
    strategies × estimators × heading sources): run now (``full``: writes ``figures/sea_pointing.csv``) or read
    ``data/sea_pointing_6dof.csv``."""
    from thesis_lib.paths import DATA

    if full:
        rows = sea_pointing.study(duration_s=FULL_6DOF_DURATION_S,
                                  settle_s=FULL_6DOF_SETTLE_S, jobs=2)
        return rows, str(sea_pointing.write_csv(rows))
    return (sea_pointing.read_csv(DATA / PRECOMPUTED_6DOF),
            f"data/{PRECOMPUTED_6DOF} (precomputed)")


def lever_arm_numbers(sea_state=6, heights=(0.0, 5.0, 15.0), seconds: float = 120.0,
                      seed: int = 2016) -> dict:
    """What an accelerometer on a mast "sees" as roll: ``atan2(f_y, f_z)`` of the specific force
    at ``(0, 0, h)`` (:meth:`thesis_lib.data.sea.ShipMotion.specific_force`) against the true
    roll, and the RMS of the difference per height (degrees)."""
    m = sea_pointing.motion_for(sea_state, seed)
    t = np.arange(0.0, seconds, 0.05)
    roll = m.attitude(t)[:, 0]
    tilt, rms = {}, {}
    for h in heights:
        f = m.specific_force(t, lever_arm_m=(0.0, 0.0, h))
        tilt[h] = np.arctan2(f[:, 1], f[:, 2])
        rms[h] = float(np.degrees(np.sqrt(np.mean((tilt[h] - roll) ** 2))))
    return {"t": t, "roll": roll, "tilt": tilt, "rms_deg": rms, "motion": m}
