"""Notebook 05 (sensor noise and the Shapiro–Wilk test, thesis §5.2): widget and exercises.

The widget picks ``n`` consecutive samples of the real MPU6050 + HMC5883L at rest (sunsided,
EUPL-1.2) and shows the three angle histograms with Shapiro–Wilk's W and p (Eq 3.13). The
exercises go from "move a slider and explain" to "write Eq 3.13".
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from thesis_lib.estimators import normality
from thesis_lib.sensors import attitude as sensors
from thesis_lib.classroom import core

__all__ = ["rest_angles", "shapiro_on_rest", "show_shapiro", "make_widget",
           "check_rejection_fraction", "check_r_factor", "check_w_statistic", "ANGLES"]

ANGLES = ("roll", "pitch", "yaw")


@lru_cache(maxsize=1)
def rest_angles() -> np.ndarray:
    """Roll, pitch, yaw (rad, (N, 3)) of every fresh-magnetometer row of the sunsided
    10-minute stationary recording, conditioned with ``sunsided_conditioning()`` (datasheet
    constants, axis signs, fitted hard-iron offset) — the samples of figures 27–31."""
    from thesis_lib.data import datasets

    rec = datasets.load_sunsided("unmoved").to_recording()
    fresh = np.flatnonzero(rec.mag_new)
    return sensors.angles_from_recording(rec, datasets.sunsided_conditioning(), fresh)


def shapiro_on_rest(n: int, start: int = 1000, angles: np.ndarray | None = None
                    ) -> core.Readout:
    """Shapiro–Wilk (Royston, as ``swtest.m`` and scipy) of ``n`` samples from ``start``.

    Returns
    -------
    Readout
        ``W``, ``p`` and ``std_deg`` (std with n − 1, as MATLAB's ``std.m``): arrays (3,) in
        the order roll, pitch, yaw; ``n`` and ``start``.
    """
    ang = rest_angles() if angles is None else np.asarray(angles, float)
    n, start = int(n), int(start)
    if not 3 <= n <= 5000:
        raise ValueError(f"n must be in 3…5000 (Royston's range), got {n}")
    if start < 0 or start + n > len(ang):
        raise ValueError(f"start {start} + n {n} exceeds the {len(ang)} samples at rest")
    x = np.degrees(ang[start:start + n])
    tests = [normality.shapiro_wilk(x[:, k], "royston") for k in range(3)]
    return core.Readout(W=np.array([t.W for t in tests]), p=np.array([t.p for t in tests]),
                        std_deg=x.std(axis=0, ddof=1), n=n, start=start)


def show_shapiro(n: int = 50, start: int = 1000) -> core.Readout:
    """Widget view: the three angle histograms with W and p in their titles."""
    import matplotlib.pyplot as plt

    res = shapiro_on_rest(n, start)
    x = np.degrees(rest_angles()[start:start + n])
    fig, axes = plt.subplots(1, 3, figsize=(11, 3))
    bins = max(5, min(30, int(round(math.sqrt(n)))))
    for k, (ax, name) in enumerate(zip(axes, ANGLES)):
        ax.hist(x[:, k] - x[:, k].mean(), bins=bins, color="tab:blue", alpha=0.7, edgecolor="k")
        verdict = "passes" if res["p"][k] > 0.05 else "rejected"
        ax.set_title(f"{name}: std {res['std_deg'][k]:.3f}°\nW = {res['W'][k]:.4f}, "
                     f"p = {res['p'][k]:.3f} "
                     f"({verdict} at 0.05)", fontsize=9)
        ax.set_xlabel("deviation from the mean [deg]")
    fig.suptitle(f"{n} samples at rest from sample {start} (real MPU6050 + HMC5883L, "
                 "sunsided)", fontsize=10)
    fig.tight_layout()
    core.close_figure(fig)
    return res


def make_widget():
    """``interact`` over the sample size ``n`` and the window's first sample."""
    from ipywidgets import IntSlider

    return core.build_interact(
        show_shapiro,
        n=IntSlider(value=50, min=10, max=2000, step=10, description="n samples",
                    continuous_update=False),
        start=IntSlider(value=1000, min=0, max=40000, step=50, description="start",
                        continuous_update=False))


# ------------------------------------------------------------------------------- exercises
@core.check("Keep n = 50 and slide `start`: p jumps around. If the noise is Gaussian, "
            "how often does p fall below the test's level by chance alone?",
            "Under the null hypothesis p is uniformly distributed on (0, 1).",
            "The level of a test is its false-alarm rate; the answer is a fraction, not a "
            "percentage.")
def check_rejection_fraction(answer, n: int = 50) -> core.CheckResult:
    """Exercise 1: the fraction of windows of ``n`` samples a 5 % Shapiro–Wilk test rejects
    when the noise is white and Gaussian (and, once right, what the real file gives)."""
    from thesis_lib.data.datasets import DatasetError

    try:
        ang = np.degrees(rest_angles())
    except DatasetError as err:
        return core.not_yet("this check", f"it needs the sunsided recording: {err}")
    level = 0.05
    result = core.check_number(answer, level, 1e-9, "fraction rejected", slips=(),
                               mistakes=[(100 * level, "that is a percentage; the answer is a "
                                                       "fraction between 0 and 1"),
                                         (1 - level, "that is the fraction a test keeps"),
                                         (0.0, "even perfectly Gaussian noise gives small p "
                                               "values now and then")])
    if result:
        rates = [normality.window_rejection_rate(ang[:, k], n)["rate"] for k in range(3)]
        seen = ", ".join(f"{a} {r:.3f}" for a, r in zip(ANGLES, rates))
        print("  under normality p is uniform on (0, 1), so a 5 % test rejects 5 % of the "
              f"windows whatever n is. The 10-minute file, windows of {n}: {seen}")
    return result


@core.check("R is a variance: it goes with the square of the standard deviation.",
            "Write R in rad² both ways: (0.23 rad)² and (0.23° in rad)²; take their ratio.",
            "0.23° is 0.23·π/180 rad.")
def check_r_factor(answer) -> core.CheckResult:
    """Exercise 3: by what factor is ``R_angle = 0.23²`` too large if 0.23 was a standard
    deviation in degrees used as radians?"""
    want = (180.0 / math.pi) ** 2
    return core.check_number(answer, want, 1.0, "R_angle / (0.23°)²",
                             "(0.23 rad)² / (0.23 · π/180 rad)² = (180/π)²: the filter "
                             "believes its angles are that much noisier than they are",
                             slips=(),
                             mistakes=[(180.0 / math.pi, "that is the factor on the standard "
                                                         "deviation; R is its square"),
                                       (1.0 / want, "that is its inverse: R is too large, so "
                                                    "the factor is above 1"),
                                       (math.pi / 180.0, "that is the inverse of the factor on "
                                                         "the standard deviation")])


@core.check("Sort x; W = (Σ a_i (x_(n+1−i) − x_(i)))² / Σ (x_i − x̄)², i = 1 … n/2.",
            "a_half[0] pairs the largest value with the smallest, a_half[1] the second "
            "largest with the second smallest, and so on.",
            "Square the weighted sum of the differences; divide by the sum of squared "
            "deviations from the mean.")
def check_w_statistic(answer, seed: int | None = None) -> core.CheckResult:
    """Exercise 2: a function ``(x, a_half) -> W`` implementing Eq 3.13, with the thesis's
    coefficients ``a_half`` (a_1 ≥ a_2 ≥ …, Tables 9–10); checked on fresh random normal and
    exponential samples against W written here as (a·x_sorted)²/SS with the full
    antisymmetric coefficient vector."""
    refused = core.student_function(answer, "your W function")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    for n in (28, 37, 50):
        a = normality.thesis_coefficients(n)
        full = np.zeros(n)
        full[:len(a)], full[n - len(a):] = -np.asarray(a), np.asarray(a)[::-1]
        for draw in ("normal", "exponential"):
            x = rng.standard_normal(n) if draw == "normal" else rng.exponential(size=n)
            want = float(full @ np.sort(x)) ** 2 / float(np.sum((x - x.mean()) ** 2))
            verdict, got = core.call_written(answer, "your W function", check_w_statistic.hint,
                                             x.copy(), a.copy())
            if verdict is not None:
                return verdict
            try:
                got = float(got)
            except (TypeError, ValueError):
                return core.not_yet("your W function", f"it returned {got!r}, not a number")
            if abs(got - want) > 1e-9:
                why = ("W is at most 1, yours is larger" if got > 1 + 1e-9 else
                       "W is positive" if got < 0 else
                       f"for a {draw} sample of n = {n} it is not Eq 3.13's W")
                return core.not_yet("your W function", why,
                                    hint="did you sort x and pair x_(n+1−i) with x_(i)?")
    return core.right("Eq 3.13 reproduced on six fresh samples (normal and exponential, "
                      "n = 28…50)")
