"""The printed filter, the sketch and Lauszus side by side (thesis §3.3.3, Appendix C): the
studies of notebook 06's section on the sketch.

* :func:`filterpy_agreement` — the library's textbook forms against ``filterpy`` on a seeded
  synthetic sine, and how far the sketch's in-place covariance update is from them.
* :func:`steady_state_gains` — the gains K0 (angle), K1 (bias) and the asymmetry
  ``P10 − P01`` after 200 s at rest, per loop time and form.
* :func:`inplace_effect` — from those: how much the in-place overwrite changes K0 and K1.
* :func:`knock_overshoot` — the small-Q filter's largest roll error during figure 33's
  manoeuvre (before the knock), on a correctly and a 3×-decoded gyro.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from thesis_lib.estimators import kalman

__all__ = ["filterpy_agreement", "steady_state_gains", "inplace_effect", "knock_overshoot"]

TEXTBOOK_FORMS = ("thesis_corrected", "equations", "lauszus")


def filterpy_agreement(seed: int = 2016, n: int = 2000, dt: float = 0.02) -> dict[str, float]:
    """Max |ours − filterpy| (rad) per textbook form, and ``"thesis (in-place)"``: the sketch
    against filterpy run with the sketch's Q (which cannot express the overwrite).

    Synthetic: a 0.3 Hz, 0.6 rad sine, a gyro with a 4.5 °/s bias and 0.01 rad/s noise, an
    angle measurement with 0.05 rad noise (seeded).
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    truth = 0.6 * np.sin(2 * np.pi * 0.3 * t)
    gyro = np.gradient(truth, dt) + np.radians(4.5) + 0.01 * rng.standard_normal(n)
    z = truth + 0.05 * rng.standard_normal(n)
    out = {}
    for form in TEXTBOOK_FORMS:
        ours = kalman.AngleKalman(form=form).run(z, gyro, dt)
        out[form] = float(np.max(np.abs(ours - kalman.run_filterpy(z, gyro, dt, form=form))))
    sketch = kalman.AngleKalman(form="thesis").run(z, gyro, dt)
    out["thesis (in-place)"] = float(np.max(np.abs(
        sketch - kalman.run_filterpy(z, gyro, dt, form="thesis_corrected"))))
    return out


def steady_state_gains(dts: Sequence[float] = (0.0044, 0.05),
                       forms: Sequence[str] = ("thesis", "thesis_corrected", "equations"),
                       horizon: float = 200.0) -> list[dict]:
    """Gains after ``horizon`` s of zero input at the thesis's σ1, σ2, R, per DT and form.

    Returns rows ``{"dt", "form", "K0", "K1", "asym"}`` (``asym`` = P10 − P01).
    """
    rows = []
    for dt in dts:
        n = int(horizon / dt)
        for form in forms:
            r = kalman.run_batch(np.zeros(n), np.zeros(n), dt, form=form, return_all=True)
            rows.append({"dt": float(dt), "form": form, "K0": float(r.K[0, 0]),
                         "K1": float(r.K[0, 1]), "asym": float(r.P[0, 1, 0] - r.P[0, 0, 1])})
    return rows


def inplace_effect(rows: list[dict]) -> dict[float, dict[str, float]]:
    """Relative change of K0 and K1 (thesis in-place vs thesis_corrected) per DT, and the
    ratio of the printed filter's K0 to the sketch's (``"printed_over_sketch_K0"``)."""
    by = {(r["dt"], r["form"]): r for r in rows}
    out = {}
    for dt in sorted({r["dt"] for r in rows}):
        sk, co, eq = by[(dt, "thesis")], by[(dt, "thesis_corrected")], by[(dt, "equations")]
        out[dt] = {"K0": sk["K0"] / co["K0"] - 1, "K1": sk["K1"] / co["K1"] - 1,
                   "printed_over_sketch_K0": eq["K0"] / sk["K0"]}
    return out


def knock_overshoot(dist, window: tuple[float, float] = (5.0, 16.0), case: str = "fig33"
                    ) -> float:
    """Largest |roll error| (deg) of ``case`` in ``window`` (s, before the knock) of a
    :class:`thesis_lib.estimators.tuning.DisturbanceResult`."""
    from thesis_lib.estimators.tuning import angle_error

    sel = (dist.t > window[0]) & (dist.t < window[1])
    return float(np.degrees(np.max(np.abs(angle_error(dist.est[case][sel, 0],
                                                      dist.truth[sel, 0])))))
