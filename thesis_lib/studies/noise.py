"""The sensor-noise and Shapiro–Wilk studies of notebook 05 (thesis §5.2, §3.3.1, Appendix A).

* :func:`agreement_with_scipy` — our Royston Shapiro–Wilk against ``scipy.stats.shapiro``.
* :func:`coefficient_rounding` — the thesis's two-decimal Tables 9–10 against Royston's
  coefficients rounded the same way.
* :func:`table_method_effect` — what the two-decimal coefficients and Table 11 do to W, p and
  the decisions, on seeded normal and exponential samples.
* :func:`royston_p_at_table11` — Royston's p evaluated at Table 11's own percentage points.
* :func:`raw_magnetometer_tests` — Shapiro–Wilk on the raw (few-level) magnetometer counts.

Every random draw is seeded; the samples are synthetic (labelled so in the notebook).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from thesis_lib.estimators import normality

__all__ = ["agreement_with_scipy", "coefficient_rounding", "table_method_effect",
           "royston_p_at_table11", "raw_magnetometer_tests"]

_DRAWS = ("normal", "uniform", "exponential", "t3")


def _draw(rng: np.random.Generator, dist: str, n: int) -> np.ndarray:
    if dist == "normal":
        return rng.standard_normal(n)
    if dist == "uniform":
        return rng.uniform(size=n)
    if dist == "exponential":
        return rng.exponential(size=n)
    return rng.standard_t(3, size=n)


def agreement_with_scipy(ns: Sequence[int] = (3, 5, 8, 11, 12, 28, 50, 200, 1000, 5000),
                         seed: int = 2016) -> dict:
    """Royston's W and p (``normality.shapiro_wilk``) vs scipy's compiled ``swilk``.

    Returns ``rows`` (n, sample, W ours, W scipy, p ours, p scipy) over normal, uniform,
    exponential and t₃ samples of each n, and the maxima ``max_dw``, ``max_dp``.
    """
    from scipy import stats

    rng = np.random.default_rng(seed)
    rows = []
    for n in ns:
        for dist in _DRAWS:
            x = _draw(rng, dist, n)
            w, p = normality.shapiro_wilk(x, "royston")
            ref = stats.shapiro(x)
            rows.append((n, dist, w, float(ref.statistic), p, float(ref.pvalue)))
    return {"rows": rows, "max_dw": max(abs(r[2] - r[3]) for r in rows),
            "max_dp": max(abs(r[4] - r[5]) for r in rows)}


def coefficient_rounding() -> list[dict]:
    """Per n of Tables 9–10: the worst |a_thesis − round(a_royston, 2)|, where (i), and
    ``2 Σ a_i²`` (exactly 1 for exact coefficients)."""
    out = []
    for n in normality.THESIS_N:
        a = normality.thesis_coefficients(n)
        r = normality.royston_coefficients(n)[::-1][: n // 2]
        d = np.abs(a - np.round(r, 2))
        out.append({"n": int(n), "worst_i": int(np.argmax(d)) + 1, "worst": float(d.max()),
                    "sum_sq": 2 * float(np.sum(a ** 2))})
    return out


def table_method_effect(n: int = 50, reps_normal: int = 2000, reps_exponential: int = 300,
                        seed: int = 1, alpha: float = 0.05) -> dict:
    """The thesis's table method (two-decimal coefficients, p from Table 11) against Royston's.

    Returns, for seeded normal samples: ``dw_mean``, ``dw_sd``, ``dw_max`` (W_thesis −
    W_royston), ``reject_thesis``, ``reject_royston`` (rejection rates at ``alpha``),
    ``flipped`` (fraction of differing decisions); for exponential samples
    ``reject_thesis_exp``, ``reject_royston_exp``.
    """
    rng = np.random.default_rng(seed)
    res = {}
    for dist, reps in (("normal", reps_normal), ("exponential", reps_exponential)):
        rows = []
        for _ in range(reps):
            x = _draw(rng, dist, n)
            wt, pt = normality.shapiro_wilk(x, "thesis")
            wr, pr = normality.shapiro_wilk(x, "royston")
            rows.append((wt, wr, pt, pr))
        res[dist] = np.array(rows)
    dn, de = res["normal"], res["exponential"]
    dw = dn[:, 0] - dn[:, 1]
    return {"dw_mean": float(dw.mean()), "dw_sd": float(dw.std()),
            "dw_max": float(np.abs(dw).max()),
            "reject_thesis": float(np.mean(dn[:, 2] < alpha)),
            "reject_royston": float(np.mean(dn[:, 3] < alpha)),
            "flipped": float(np.mean((dn[:, 2] < alpha) != (dn[:, 3] < alpha))),
            "reject_thesis_exp": float(np.mean(de[:, 2] < alpha)),
            "reject_royston_exp": float(np.mean(de[:, 3] < alpha))}


def royston_p_at_table11(ns: Sequence[int] = (5, 10, 20, 30, 40, 50)) -> dict:
    """Royston's p at each percentage point W of Table 11: ``levels`` (the table's p) and
    ``p[n]`` (Royston's p at the same W), so a row equal to ``levels`` means agreement."""
    levels, crit = normality.thesis_critical_table()
    return {"levels": np.asarray(levels, float),
            "p": {int(n): np.array([normality.royston_p_value(w, n) for w in crit[n]])
                  for n in ns}}


def raw_magnetometer_tests(mag_counts: np.ndarray) -> list[dict]:
    """Shapiro–Wilk of each raw magnetometer axis (int counts): levels, std, W, p."""
    mag = np.asarray(mag_counts, float)
    out = []
    for k in range(mag.shape[1]):
        w, p = normality.shapiro_wilk(mag[:, k])
        out.append({"axis": "xyz"[k], "levels": int(np.unique(mag[:, k]).size),
                    "std": float(mag[:, k].std(ddof=1)), "W": float(w), "p": float(p)})
    return out
