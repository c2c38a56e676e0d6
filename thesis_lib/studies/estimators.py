"""Orientation estimators on the BROAD trials: the comparison table and the onboard tuning.

Every estimator of :mod:`thesis_lib.estimators.orientation` runs on every shipped BROAD trial at the
recording's 285.7 Hz and at the firmware's rate (every 6th sample: 47.6 Hz, the closest to the
firmware's 50 Hz loop that BROAD's clock allows; a 50 Hz loop reads one instantaneous sample
per iteration, so the samples are taken as they are, not averaged) and is scored with BROAD's
metric (:func:`thesis_lib.estimators.orientation.broad_errors`).

The onboard estimator's parameters were tuned with :func:`tune_onboard` (seeded coordinate
descent, :data:`TUNE_SEED`) on :data:`TUNE_TRIALS` only, six of the eleven shipped trials
(since issue 19 with trial 15, fast translation up to 5.5 g); :data:`HELDOUT_TRIALS` (the other
five shipped ones) are reported separately, and the project holds further BROAD trials that the
repository does not ship.
"""
from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from thesis_lib.core import hardware
from thesis_lib.data import datasets
from thesis_lib.estimators.orientation import ESTIMATORS, broad_errors, estimate, qfilter

__all__ = ["TUNE_TRIALS", "HELDOUT_TRIALS", "DECIMATIONS", "ESTIMATOR_NAMES", "TrialData",
           "trial_data", "score", "INITIAL_DESIGN", "comparison", "TuneResult", "tune_onboard", "TUNE_GRID",
           "TUNE_SEED", "ratio_summary"]

TUNE_TRIALS = ("02_undisturbed_slow_rotation_B", "07_undisturbed_fast_rotation_B",
               "11_undisturbed_slow_translation_B", "15_undisturbed_fast_translation_A",
               "24_disturbed_tapping_A", "32_disturbed_attached_magnet_1cm")
"""Trials the onboard tuning sees: slow and fast rotation, slow and fast (up to 5.5 g)
translation, tapping, a magnet attached to the sensor."""

HELDOUT_TRIALS = ("05_undisturbed_slow_rotation_with_breaks_B",
                  "14_undisturbed_slow_translation_with_breaks_B",
                  "27_disturbed_phone_vibration_B", "31_disturbed_stationary_magnet_D",
                  "36_disturbed_attached_magnet_5cm")
"""Shipped trials the tuning's objective never sees: breaks, vibration, a stationary magnet, a
weaker attached magnet. (The issue-19 redesign looked at every shipped trial's errors, so
these are held out of the search, not of the designer's eyes; the project keeps further
BROAD trials, fast translation among them, that the repository does not ship.)"""

DECIMATIONS = {1: "285.7 Hz", 6: "47.6 Hz"}
"""Sample step → label: BROAD's rate and the firmware's (about 50 Hz)."""

ESTIMATOR_NAMES = ("thesis", "madgwick", "mahony", "fusion", "vqf", "onboard")


@dataclass
class TrialData:
    """One BROAD trial at one sample step ``decimate`` (rows ``0, d, 2d, ...``)."""

    trial: datasets.BroadTrial
    decimate: int
    gyr: np.ndarray
    acc: np.ndarray
    mag: np.ndarray
    rate_hz: float

    @property
    def name(self) -> str:
        return self.trial.name


_CACHE: dict[str, datasets.BroadTrial] = {}


def trial_data(name: str, decimate: int = 1) -> TrialData:
    """Load (cached) a BROAD trial and keep every ``decimate``-th sample."""
    d = int(decimate)
    if d < 1 or d != decimate:
        raise ValueError(f"decimate must be a positive integer, got {decimate!r}")
    key = datasets.REGISTRY[name].name if name in datasets.REGISTRY else name
    tr = _CACHE.get(key) or datasets.load_broad(name)
    _CACHE[tr.name] = tr
    return TrialData(trial=tr, decimate=d, gyr=np.ascontiguousarray(tr.gyr[::d]),
                     acc=np.ascontiguousarray(tr.acc[::d]), mag=np.ascontiguousarray(tr.mag[::d]),
                     rate_hz=tr.sampling_rate / d)


def score(est: str, data: TrialData, **params) -> dict:
    """Run estimator ``est`` on ``data`` and return BROAD's errors, the wall time and the
    quaternions (key ``"q"``)."""
    t0 = time.perf_counter()
    q = estimate(est, data.gyr, data.acc, data.mag, data.rate_hz, **params)
    dt = time.perf_counter() - t0
    e = broad_errors(q, data.trial, decimate=data.decimate)
    return {"estimator": est, "trial": data.name, "rate": DECIMATIONS.get(data.decimate,
            f"{data.rate_hz:.1f} Hz"), "decimate": data.decimate, "total": e["total"],
            "heading": e["heading"], "inclination": e["inclination"], "n": e["n"],
            "seconds": dt, "q": q}


def comparison(trials: Iterable[str] | None = None, estimators: Sequence[str] = ESTIMATOR_NAMES,
               decimations: Sequence[int] = tuple(DECIMATIONS), *,
               skip: Iterable[tuple[str, int]] = ()) -> list[dict]:
    """Every estimator on every trial at every sample step: one row each (no quaternions).

    ``skip`` lists ``(estimator, decimate)`` pairs not to run (e.g. the slow pure-Python
    ``ahrs`` filters at 285.7 Hz in a quick notebook run).
    """
    trials = datasets.names("broad") if trials is None else list(trials)
    skip = set(skip)
    rows = []
    for name in trials:
        for d in decimations:
            data = trial_data(name, d)
            for est in estimators:
                if est not in ESTIMATORS:
                    raise KeyError(f"unknown estimator {est!r}")
                if (est, d) in skip:
                    continue
                r = score(est, data)
                r.pop("q")
                r["split"] = ("tune" if data.name in TUNE_TRIALS else
                              "held-out" if data.name in HELDOUT_TRIALS else "other")
                rows.append(r)
    return rows


def ratio_summary(rows: list[dict], of: str = "onboard", to: str = "vqf") -> list[dict]:
    """Per trial and rate, ``total(of) / total(to)``; plus median and max per rate and split."""
    by = {(r["estimator"], r["trial"], r["decimate"]): r for r in rows}
    out = []
    for (est, trial, d), r in sorted(by.items(), key=lambda kv: (kv[0][2], kv[0][1])):
        if est != of or (to, trial, d) not in by:
            continue
        ref = by[(to, trial, d)]
        out.append({"trial": trial, "decimate": d, "split": r.get("split", ""),
                    of: r["total"], to: ref["total"], "ratio": r["total"] / ref["total"]})
    return out


# --------------------------------------------------------------------------- tuning

INITIAL_DESIGN: dict[str, float] = {
    "tau_lp": 2.0, "tau_acc": 2.0, "tau_mag": 6.0, "acc_gate": 10.0, "rest_gyr": 0.04,
    "rest_acc": 0.05, "tau_rest": 1.5, "mag_norm": 0.10, "mag_dip": 0.10, "t_newref": 20.0,
    "tau_bias": 100.0}
"""The hand-chosen starting point of the tuning (time constants of a few seconds as VQF's,
disturbance thresholds of VQF's size: 10 % of the norm, about 6° of dip; the tilt gain
hardly reduced by motion; ``tau_bias``, not in :data:`TUNE_GRID`, is a design choice).
``tune_onboard(start=INITIAL_DESIGN)`` gives the firmware's ``QF_DEFAULT_*`` values."""

TUNE_GRID: dict[str, tuple[float, ...]] = {
    "tau_lp": (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0),
    "tau_acc": (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0),
    "tau_mag": (2.0, 3.0, 4.0, 6.0),
    "acc_gate": (0.1, 0.2, 0.5, 1.0, 2.0, 10.0),
    "rest_gyr": (0.02, 0.04, 0.08),
    "rest_acc": (0.03, 0.05, 0.1),
    "tau_rest": (0.5, 1.0, 1.5, 3.0),
    "mag_norm": (0.04, 0.06, 0.08, 0.1, 0.15, 0.2),
    "mag_dip": (0.04, 0.06, 0.08, 0.1, 0.15, 0.2),
    "t_newref": (5.0, 10.0, 20.0, 40.0, 60.0),
}
"""Values tried for each parameter by :func:`tune_onboard`. Four design limits, not tuned: the
rest thresholds at least 5 sigma of the MPU6050's noise at 50 Hz (about 0.0017 rad/s and 2.7 mg
per axis; BROAD's IMU is quieter, and a rest test tuned to it would never see the UNO at rest:
rest_gyr >= 0.02 rad/s, rest_acc >= 0.03 g); the
heading time constant at most 6 s (the static-pose target, <= 1° a few seconds after power-up
with an unknown gyro bias, is not in BROAD's objective and needs the heading settled); the
magnetometer thresholds no tighter than 4 % (BROAD's field norm has about 1.6 % noise, so
tighter ones reject the undisturbed field), and a lasting field is always adopted within a
minute (a reference that never adapts, which the tuning trials' 1 cm magnet would favour,
cannot follow a base moved to another place: VQF adopts one too).

The bias's time constants in motion (``tau_bias`` and ``QF_BIAS_TAU0``, issue 19) are not
tuned here either: BROAD's trials begin at rest, where the bias is measured, and last minutes,
so this objective would switch the learning in motion off (``tau_bias`` → ∞), while a ship
never rests. ``QF_BIAS_TAU0`` = 10 s (until a first rest) was chosen on the seeded sea
simulation of :mod:`thesis_lib.studies.qfilter_sea` (sea state 6, 1.4 °/s bias), and
``tau_bias`` = 100 s (after a rest) follows a drifting bias at a small cost on BROAD's
translation trials (median ratio 0.97 → 1.01 at 285.7 Hz against no learning in motion).
Both were checked on every shipped trial, the held-out ones included, but not fitted to them;
:func:`tune_onboard`, re-run after the change, moved ``tau_lp`` from 2.0 to 1.5 s (the other
parameters stayed), and the firmware's defaults follow it."""

TUNE_SEED = 19
"""Seed of :func:`tune_onboard`'s parameter order (issue 19)."""


@dataclass
class TuneResult:
    """Outcome of :func:`tune_onboard`: the best parameters, their objective, the history
    ``(parameter, value, objective)`` of every evaluation, and the VQF references used."""

    params: dict[str, float]
    objective: float
    history: list[tuple[str, float, float]] = field(default_factory=list)
    vqf_total: dict[tuple[str, int], float] = field(default_factory=dict)
    trials: tuple[str, ...] = ()


def tune_onboard(trials: Sequence[str] = TUNE_TRIALS, decimations: Sequence[int] = (1, 6), *,
                 start: dict[str, float] | None = None,
                 grid: dict[str, Sequence[float]] | None = None, sweeps: int = 2,
                 seed: int = TUNE_SEED) -> TuneResult:
    """Seeded coordinate-descent search of the onboard estimator's parameters.

    Objective, over ``trials`` × ``decimations`` (VQF with its defaults on the same data as the
    yardstick): ``0.5 · mean(log r) + 0.5 · max(log r)``, ``r = total_onboard / total_vqf``,
    after the two targets (the typical ratio and the worst trial); the max term keeps one trial
    where the onboard filter wins by far (e.g. the attached magnet) from paying for a loss on
    another. Each sweep goes through the parameters of ``grid`` in an order drawn from
    ``numpy.random.default_rng(seed)`` and keeps, for each, the grid value with the lowest
    objective (the others held): the same seed gives the same result. Only ``trials`` are
    loaded.
    """
    grid = TUNE_GRID if grid is None else grid
    rng = np.random.default_rng(seed)
    cases = [trial_data(n, d) for n in trials for d in decimations]
    vqf_total = {(c.name, c.decimate): score("vqf", c)["total"] for c in cases}

    def objective(p: dict[str, float]) -> float:
        logs = []
        for c in cases:
            q = qfilter.run(c.gyr, c.acc / hardware.STANDARD_GRAVITY, c.mag, 1.0 / c.rate_hz, **p)
            tot = broad_errors(q, c.trial, decimate=c.decimate)["total"]
            logs.append(math.log(tot / vqf_total[(c.name, c.decimate)]))
        return 0.5 * sum(logs) / len(logs) + 0.5 * max(logs)

    best = dict(INITIAL_DESIGN if start is None else start)
    best_obj = objective(best)
    history = [("start", float("nan"), best_obj)]
    names = list(grid)
    for _ in range(int(sweeps)):
        for i in rng.permutation(len(names)):
            name = names[int(i)]
            for v in grid[name]:
                if v == best[name]:
                    continue
                trial_p = {**best, name: float(v)}
                obj = objective(trial_p)
                history.append((name, float(v), obj))
                if obj < best_obj - 1e-9:
                    best, best_obj = trial_p, obj
    return TuneResult(params=best, objective=best_obj, history=history, vqf_total=vqf_total,
                      trials=tuple(c.name for c in cases[::len(decimations)]))
