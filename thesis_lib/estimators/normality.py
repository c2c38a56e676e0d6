"""Shapiro-Wilk normality test from first principles (Eq 3.13, Appendix A).

``W = (sum_i a_i x_(i))^2 / sum_i (x_i - mean)^2`` with the ordered sample ``x_(i)``.

Three ways to get the coefficients and the p-value:

``method="thesis"``
    The thesis's Appendix A: coefficients of Tables 9-10 (n = 28...50, two decimals as
    printed; Tables 7-8 for n <= 27 were lost, so those n raise :class:`ThesisTableError`) and
    the p-value by linear interpolation of W along the n-row of Table 11 (percentage points at
    p = 0.01 ... 0.99; outside that range p is clipped to 0.01 or 0.99 -- use
    :func:`thesis_p_value` to see the bound).
``method="royston"``
    Royston's approximation for any ``3 <= n <= 5000`` (Royston 1992, "Approximating the
    Shapiro-Wilk W-test for non-normality", Stat. Comput. 2:117-119, and Algorithm AS R94,
    Appl. Statist. 44:547-551, 1995): coefficients from the expected normal order statistics
    ``m_i = Phi^-1((i - 3/8)/(n + 1/4))`` with polynomial corrections of the two outermost
    ones, the p-value from a normalising transform of ``log(1 - W)``. This is what
    ``scipy.stats.shapiro`` (swilk.c) and MATLAB's ``swtest.m`` (for platykurtic samples) do.
``method="swtest"``
    What ``swtest.m`` (the MATLAB file the thesis ran) does: Shapiro-Wilk (Royston) when the
    sample kurtosis is <= 3, otherwise the Shapiro-Francia W' (squared correlation of the
    sorted sample with ``m``) with Royston's (1993) approximation of its p-value.

All code here is written from the published formulas.
"""
from __future__ import annotations

import csv
import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ndtr, ndtri

from thesis_lib.paths import DATA

__all__ = ["ShapiroResult", "ThesisTableError", "shapiro_wilk", "w_statistic",
           "royston_coefficients", "royston_p_value", "thesis_coefficients",
           "thesis_p_value", "thesis_critical_table", "thesis_coefficient_table",
           "shapiro_francia", "compare_methods", "THESIS_N", "rejection_rate",
           "quantised_rejection_rate", "noise_stats",
           "window_rejection_rate"]

THESIS_N = range(28, 51)
"""Sample sizes whose coefficients survive in the thesis text (Tables 9-10)."""

COEFF_CSV = DATA / "thesis_table9_10_sw_coefficients.csv"
CRITICAL_CSV = DATA / "thesis_table11_sw_critical_w.csv"


class ShapiroResult(NamedTuple):
    """``(W, p)`` -- unpacks like scipy's result."""

    W: float
    p: float


class ThesisTableError(ValueError):
    """The thesis's table does not cover this sample size."""


def _read_csv(path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


@lru_cache(maxsize=None)
def thesis_coefficient_table() -> dict[int, np.ndarray]:
    """Tables 9-10: ``{n: array of a_1..a_ceil(n/2)}`` exactly as printed (two decimals)."""
    out: dict[int, dict[int, float]] = {}
    for row in _read_csv(COEFF_CSV):
        out.setdefault(int(row["n"]), {})[int(row["i"])] = float(row["a"])
    return {n: np.array([d[i] for i in sorted(d)]) for n, d in sorted(out.items())}


@lru_cache(maxsize=None)
def thesis_critical_table() -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """Table 11: ``(p_levels, {n: W at those levels})`` for n = 5...50."""
    rows = _read_csv(CRITICAL_CSV)
    keys = [k for k in rows[0] if k != "n"]
    levels = np.array([float(k[1:]) for k in keys])
    return levels, {int(r["n"]): np.array([float(r[k]) for k in keys]) for r in rows}


def thesis_coefficients(n: int) -> np.ndarray:
    """The ``floor(n/2)`` antisymmetric coefficients a_1 >= a_2 ... of Tables 9-10.

    Raises :class:`ThesisTableError` for n outside 28...50 (Tables 7-8, n <= 27, were lost).
    """
    table = thesis_coefficient_table()
    if n not in table:
        lost = " (Tables 7-8 with n <= 27 were lost in the thesis text)" if n <= 27 else ""
        raise ThesisTableError(f"method='thesis' has coefficients only for n = 28...50; "
                               f"n = {n}{lost}. Use method='royston'.")
    return table[n][: n // 2]


def thesis_p_value(W: float, n: int) -> tuple[float, str]:
    """p of ``W`` from Table 11 by linear interpolation along row ``n``.

    Returns ``(p, bound)`` with ``bound`` ``"="`` inside the table, ``"<"`` when W is below the
    0.01 point (p < 0.01, returned as 0.01) and ``">"`` above the 0.99 point.
    """
    levels, rows = thesis_critical_table()
    if n not in rows:
        raise ThesisTableError(f"Table 11 covers n = 5...50, not n = {n}")
    w = rows[n]
    if W < w[0]:
        return float(levels[0]), "<"
    if W > w[-1]:
        return float(levels[-1]), ">"
    # Table 11 as transcribed is strictly increasing along every row; should a row repeat a W
    # (three-decimal values), interpolate on the unique W values with the mean of their levels
    wu, inv = np.unique(w, return_inverse=True)
    pu = np.array([levels[inv == k].mean() for k in range(wu.size)])
    return float(np.interp(W, wu, pu)), "="


def w_statistic(x: ArrayLike, a_half: ArrayLike) -> float:
    """Eq 3.13 with the antisymmetric half ``a_half`` (a_1 pairs with x_(n) - x_(1))."""
    xs = np.sort(np.asarray(x, dtype=float))
    n = xs.size
    k = len(a_half)
    num = float(np.dot(a_half, xs[::-1][:k] - xs[:k]))
    ss = float(np.sum((xs - xs.mean()) ** 2))
    return num * num / ss


def royston_coefficients(n: int) -> np.ndarray:
    """Royston's (1992/1995) approximate coefficients, all ``n`` of them (antisymmetric)."""
    if n < 3:
        raise ValueError(f"Shapiro-Wilk needs n >= 3, got {n}")
    if n == 3:
        s = math.sqrt(0.5)
        return np.array([-s, 0.0, s])
    i = np.arange(1, n + 1)
    m = ndtri((i - 0.375) / (n + 0.25))
    mm = float(m @ m)
    c = m / math.sqrt(mm)
    u = 1.0 / math.sqrt(n)
    an = c[-1] + 0.221157 * u - 0.147981 * u**2 - 2.071190 * u**3 + 4.434685 * u**4 \
        - 2.706056 * u**5
    a = np.empty(n)
    if n > 5:
        an1 = c[-2] + 0.042981 * u - 0.293762 * u**2 - 1.752461 * u**3 + 5.682633 * u**4 \
            - 3.582633 * u**5
        eps = (mm - 2 * m[-1] ** 2 - 2 * m[-2] ** 2) / (1 - 2 * an**2 - 2 * an1**2)
        a[2:-2] = m[2:-2] / math.sqrt(eps)
        a[-1], a[-2], a[0], a[1] = an, an1, -an, -an1
    else:
        eps = (mm - 2 * m[-1] ** 2) / (1 - 2 * an**2)
        a[1:-1] = m[1:-1] / math.sqrt(eps)
        a[-1], a[0] = an, -an
    return a


def royston_p_value(W: float, n: int) -> float:
    """Royston's (1992/1995) upper-tail p of W for a normal sample of size n."""
    if n < 3:
        raise ValueError(f"Shapiro-Wilk needs n >= 3, got {n}")
    if n == 3:
        p = 6.0 / math.pi * (math.asin(math.sqrt(min(max(W, 0.75), 1.0))) - math.asin(math.sqrt(0.75)))
        return float(min(max(p, 0.0), 1.0))
    w1 = math.log(max(1.0 - W, 1e-300))
    if n <= 11:
        gamma = -2.273 + 0.459 * n
        mu = 0.5440 - 0.39978 * n + 0.025054 * n**2 - 0.0006714 * n**3
        sigma = math.exp(1.3822 - 0.77857 * n + 0.062767 * n**2 - 0.0020322 * n**3)
        arg = gamma - w1
        if arg <= 0:  # W so small that the transform leaves its domain: certainly non-normal
            return 0.0
        z = (-math.log(arg) - mu) / sigma
    else:
        ln = math.log(n)
        mu = -1.5861 - 0.31082 * ln - 0.083751 * ln**2 + 0.0038915 * ln**3
        sigma = math.exp(-0.4803 - 0.082676 * ln + 0.0030302 * ln**2)
        z = (w1 - mu) / sigma
    return float(ndtr(-z))


def shapiro_francia(x: ArrayLike) -> ShapiroResult:
    """Shapiro-Francia W' = corr(x_(i), m_i)^2 with Royston's (1993) p-value (n >= 5)."""
    xs = np.sort(np.asarray(x, dtype=float))
    n = xs.size
    if n < 5:
        raise ValueError(f"Shapiro-Francia needs n >= 5, got {n}")
    m = ndtri((np.arange(1, n + 1) - 0.375) / (n + 0.25))
    r = np.corrcoef(xs, m)[0, 1]
    w = float(r * r)
    u = math.log(n)
    v = math.log(u)
    mu = -1.2725 + 1.0521 * (v - u)
    sigma = 1.0308 - 0.26758 * (v + 2.0 / u)
    z = (math.log(max(1.0 - w, 1e-300)) - mu) / sigma
    return ShapiroResult(w, float(ndtr(-z)))


def _check_sample(x) -> np.ndarray:
    arr = np.asarray(x, dtype=float).reshape(-1)
    if arr.size < 3:
        raise ValueError(f"Shapiro-Wilk needs at least 3 samples, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"sample has a non-finite value at index {bad}: {arr[bad]}")
    if np.ptp(arr) == 0:
        raise ValueError("all samples are equal: W is undefined (zero variance)")
    return arr


def shapiro_wilk(x: ArrayLike, method: str = "royston") -> ShapiroResult:
    """Shapiro-Wilk test of normality: ``(W, p)``.

    Parameters
    ----------
    x : array_like (n,)
        The sample (any order).
    method : {"royston", "thesis", "swtest"}
        See the module docstring. ``"thesis"`` needs ``28 <= n <= 50``.

    Returns
    -------
    ShapiroResult
        ``(W, p)``; a small p (< 0.05 in the thesis) rejects normality.
    """
    arr = _check_sample(x)
    n = arr.size
    if method == "thesis":
        a = thesis_coefficients(n)
        w = w_statistic(arr, a)
        p, _ = thesis_p_value(w, n)
        return ShapiroResult(w, p)
    if method == "royston":
        if n > 5000:
            raise ValueError(f"Royston's approximation is valid for n <= 5000, got {n}")
        a = royston_coefficients(n)
        w = w_statistic(arr, a[::-1][: n // 2])
        w = min(w, 1.0)
        return ShapiroResult(w, royston_p_value(w, n))
    if method == "swtest":
        k = float(np.mean((arr - arr.mean()) ** 4) / np.mean((arr - arr.mean()) ** 2) ** 2)
        if k > 3.0:
            return shapiro_francia(arr)
        return shapiro_wilk(arr, "royston")
    raise ValueError(f"unknown method {method!r}; use 'royston', 'thesis' or 'swtest'")


def compare_methods(x: ArrayLike) -> dict:
    """One sample through every method, for side-by-side tables.

    Returns
    -------
    dict
        ``"royston"`` and ``"swtest"``: :class:`ShapiroResult`; ``"thesis"``: ``(W, p, bound)``
        with ``bound`` from :func:`thesis_p_value` (``"<"``/``">"`` where Table 11 only bounds
        p), or ``None`` when n is outside 28…50.
    """
    arr = _check_sample(x)
    out: dict = {"royston": shapiro_wilk(arr, "royston"), "swtest": shapiro_wilk(arr, "swtest"),
                 "thesis": None}
    if arr.size in THESIS_N:
        w = w_statistic(arr, thesis_coefficients(arr.size))
        out["thesis"] = (w, *thesis_p_value(w, arr.size))
    return out


def rejection_rate(samples: np.ndarray, alpha: float = 0.05, method: str = "royston") -> float:
    """Fraction of the rows of ``samples`` (reps x n) that Shapiro-Wilk rejects at ``alpha``."""
    s = np.atleast_2d(np.asarray(samples, float))
    return float(np.mean([shapiro_wilk(row, method).p < alpha for row in s]))


def quantised_rejection_rate(sigma_counts: float, n: int, reps: int = 200, alpha: float = 0.05,
                             seed: int = 2016, method: str = "royston") -> dict:
    """How often Shapiro-Wilk rejects *normal* noise of std ``sigma_counts`` after rounding to
    integer counts (an ADC), compared with the same noise unrounded.

    Returns ``{"quantised": rate, "continuous": rate, "levels": median distinct values}``.
    """
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((reps, n)) * sigma_counts + rng.uniform(0, 1, (reps, 1))
    q = np.rint(z)
    ok = np.ptp(q, axis=1) > 0
    return {"quantised": rejection_rate(q[ok], alpha, method),
            "continuous": rejection_rate(z, alpha, method),
            "levels": float(np.median([np.unique(r).size for r in q]))}


def window_rejection_rate(x: ArrayLike, n: int, alpha: float = 0.05, method: str = "royston") -> dict:
    """Split a long series into non-overlapping windows of ``n`` and test each one.

    Returns ``{"windows": k, "rate": fraction rejected}`` -- about ``alpha`` for white
    Gaussian noise, more for drift, correlation or coarse quantisation.
    """
    x = np.asarray(x, float)
    k = x.size // n
    if k == 0:
        raise ValueError(f"series of {x.size} samples is shorter than one window of {n}")
    rows = x[: k * n].reshape(k, n)
    rows = rows[np.ptp(rows, axis=1) > 0]
    return {"windows": int(rows.shape[0]), "rate": rejection_rate(rows, alpha, method)}


def noise_stats(angles_deg: np.ndarray, method: str = "royston") -> list[dict]:
    """Mean, std (ddof=1, as MATLAB's ``std.m``) and Shapiro-Wilk ``(W, p)`` per angle (deg)."""
    out = []
    for k, name in enumerate(("roll", "pitch", "yaw")):
        x = np.asarray(angles_deg)[:, k]
        w, p = shapiro_wilk(x, method=method)
        out.append({"angle": name, "n": x.size, "mean_deg": float(x.mean()),
                    "std_deg": float(x.std(ddof=1)), "W": w, "p": p,
                    "levels": int(np.unique(x).size)})
    return out
