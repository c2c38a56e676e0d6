"""Figures of §3.2 and §5.2: gravity decomposition (11) and the sensor-noise study (27-31).

Figures 27-31 of the thesis show the author's own GY-87 at rest; those recordings are not
available. They are regenerated here from the closest real data: the sunsided
MPU6050 + HMC5883L stationary recording (the same chip pair, see ``thesis_lib.data.datasets``),
conditioned with :func:`thesis_lib.data.datasets.sunsided_conditioning` (its LSB constants, its
axis signs and a fitted hard-iron offset). Each figure function takes the samples as
arguments (:func:`thesis_lib.sensors.attitude.stationary_samples`, :func:`thesis_lib.estimators.normality.noise_stats`),
so synthetic or other recordings can be shown the same way.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from thesis_lib.estimators.normality import noise_stats
from thesis_lib.sensors.attitude import stationary_samples
from thesis_lib.figures._common import save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fig11", "fig27", "fig28", "fig29", "fig30", "fig31"]

_NAMES = (("roll", r"$\gamma$ (roll)"), ("pitch", r"$\beta$ (pitch)"), ("yaw", r"$\alpha$ (yaw)"))


def fig11(roll: float = math.radians(25), pitch: float = math.radians(-20)):
    """Figure 11: decomposition of gravity on the axes of a tilted accelerometer (Eq 3.5).

    The thesis's drawing is redrawn from the model: a sensor frame tilted by ``roll`` and
    ``pitch`` (yaw plays no part, Eq 3.5), the specific-force vector ``|g| z_O`` and its
    components ``A_x, A_y, A_z`` along the body axes.
    """
    import matplotlib.pyplot as plt

    from thesis_lib.core.angles import zyx_matrices
    from thesis_lib.data.synthetic import accel_from_tilt

    r = zyx_matrices(roll=roll, pitch=pitch, yaw=0.0)
    a_body = accel_from_tilt(roll, pitch)
    fig = plt.figure(figsize=(6.5, 6))
    ax = fig.add_subplot(111, projection="3d")
    o = np.zeros(3)
    for k, (lab, col) in enumerate((("$x_O$", "0.6"), ("$y_O$", "0.6"), ("$z_O$", "0.6"))):
        e = np.eye(3)[k] * 1.15
        ax.quiver(*o, *e, color=col, arrow_length_ratio=0.06, linestyle="--", linewidth=1)
        ax.text(*(e * 1.05), lab, color="0.4")
    colors = ("tab:red", "tab:green", "tab:blue")
    for k, lab in enumerate(("x_B", "y_B", "z_B")):
        e = r[:, k]
        ax.quiver(*o, *e, color=colors[k], arrow_length_ratio=0.08, linewidth=2)
        ax.text(*(e * 1.1), f"${lab}$", color=colors[k])
        comp = a_body[k] * e  # component of g along this body axis, drawn in the world
        ax.plot(*np.c_[o, comp], color=colors[k], linewidth=5, alpha=0.35)
        ax.plot(*np.c_[comp, [0, 0, 1]], color=colors[k], linestyle=":", linewidth=1)
        ax.text(*(comp + 0.12 * np.sign(a_body[k]) * e + np.array([0, 0, -0.08])),
                f"$A_{'xyz'[k]}={a_body[k]:+.2f}|g|$", color=colors[k], fontsize=9)
    ax.quiver(*o, 0, 0, 1, color="k", arrow_length_ratio=0.08, linewidth=2.5)
    ax.text(0.03, 0.03, 1.05, r"$\vec g$ (specific force, $|g|$)", color="k")
    ax.set_xlim(-1, 1), ax.set_ylim(-1, 1), ax.set_zlim(-0.2, 1.2)
    ax.set_box_aspect((1, 1, 0.7))
    ax.view_init(elev=22, azim=-50)
    ax.set_title(f"Figure 11 - gravity on a tilted sensor: roll {math.degrees(roll):.0f} deg, "
                 f"pitch {math.degrees(pitch):.0f} deg\n"
                 r"$|g|^2 = A_x^2 + A_y^2 + A_z^2$ (Eq 3.5)", fontsize=10)
    ax.set_xlabel("x (north)"), ax.set_ylabel("y (west)"), ax.set_zlabel("z (up)")
    save(fig, "fig11")
    return fig


def fig27(samples: dict | None = None) -> "Figure":
    """Figure 27: raw ADC outputs (int16 counts) of the nine channels, 50 samples at rest."""
    import matplotlib.pyplot as plt

    s = samples or stationary_samples(50)
    fig, axes = plt.subplots(3, 3, figsize=(10, 6.5), sharex=True)
    k = np.arange(len(s["rows"]))
    for i, (key, title) in enumerate((("acc", "accelerometer"), ("gyr", "gyroscope"),
                                      ("mag", "magnetometer"))):
        for j in range(3):
            ax = axes[i, j]
            ax.plot(k, s[key][:, j], ".-", ms=3, lw=0.7)
            ax.set_title(f"{title} {'xyz'[j]}", fontsize=9)
            if j == 0:
                ax.set_ylabel("counts")
    for ax in axes[-1]:
        ax.set_xlabel("sample")
    fig.suptitle(f"Figure 27 - raw outputs at rest, {k.size} samples (real MPU6050 + HMC5883L, "
                 "sunsided data)", fontsize=10)
    fig.tight_layout()
    save(fig, "fig27")
    return fig


def fig28(samples: dict | None = None) -> "Figure":
    """Figure 28: roll, pitch, yaw estimated (Eq 3.6, 3.7, 3.11) from 50 samples at rest."""
    import matplotlib.pyplot as plt

    s = samples or stationary_samples(50)
    ang = np.degrees(s["angles"])
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
    for k, (name, label) in enumerate(_NAMES):
        axes[k].plot(ang[:, k], ".-", ms=4, lw=0.8)
        axes[k].axhline(ang[:, k].mean(), color="k", lw=0.8, ls="--")
        axes[k].set_ylabel(f"{label} [deg]")
    axes[-1].set_xlabel("sample")
    fig.suptitle(f"Figure 28 - orientation estimate at rest, {ang.shape[0]} samples",
                 fontsize=10)
    fig.tight_layout()
    save(fig, "fig28")
    return fig


def _hist_fig(name: str, ang_deg: np.ndarray, bins: int, method: str):
    import matplotlib.pyplot as plt

    stats = noise_stats(ang_deg, method)
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for k, (st, (_, label)) in enumerate(zip(stats, _NAMES)):
        x = ang_deg[:, k]
        axes[k].hist(x, bins=bins, color="tab:blue", alpha=0.7, edgecolor="k")
        axes[k].set_title(f"{label}\nstd {st['std_deg']:.3f} deg, W = {st['W']:.3f}, "
                          f"p = {st['p']:.3f}", fontsize=9)
        axes[k].set_xlabel("deg")
    axes[0].set_ylabel("count")
    fig.suptitle(f"Figure {name[3:]} - histograms ({bins} bins), std and Shapiro-Wilk "
                 f"({method}), {ang_deg.shape[0]} samples at rest", fontsize=10)
    fig.tight_layout()
    save(fig, name)
    return fig


def fig29(samples: dict | None = None, bins: int = 6, method: str = "royston") -> "Figure":
    """Figure 29: histograms, standard deviations and Shapiro-Wilk of gamma, beta, alpha (50).

    Six bins, as the thesis says its histograms had.
    """
    s = samples or stationary_samples(50)
    return _hist_fig("fig29", np.degrees(s["angles"]), bins, method)


def fig30(samples: dict | None = None, bins: int = 10, method: str = "royston") -> "Figure":
    """Figure 30: the same for 200 new samples ("200 novas amostras", same position).

    Default: ``stationary_samples(200, start=2000)``, a later window of the same recording that
    does not overlap figure 29's 50 samples (``start=1000``). Ten bins (the thesis gives no
    number for this figure).
    """
    s = samples or stationary_samples(200, start=2000)
    return _hist_fig("fig30", np.degrees(s["angles"]), bins, method)


def fig31(samples: dict | None = None) -> "Figure":
    """Figure 31: the fitted Gaussian error curves (Eq 3.12) of the three angles (200 samples).

    Error = estimate minus its mean; the curves use each angle's sample std.
    """
    import matplotlib.pyplot as plt

    s = samples or stationary_samples(200, start=2000)
    ang = np.degrees(s["angles"])
    err = ang - ang.mean(0)
    sig = err.std(0, ddof=1)
    x = np.linspace(-4 * sig.max(), 4 * sig.max(), 400)
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, (name, label) in enumerate(_NAMES):
        pdf = np.exp(-x**2 / (2 * sig[k] ** 2)) / (sig[k] * math.sqrt(2 * math.pi))
        ax.plot(x, pdf, label=f"{label}: $\\sigma$ = {sig[k]:.3f} deg")
    ax.set_xlabel("error [deg]")
    ax.set_ylabel("probability density [1/deg]")
    ax.set_title("Figure 31 - Gaussian error curves of the angle estimates (Eq 3.12)",
                 fontsize=10)
    ax.legend()
    save(fig, "fig31")
    return fig
