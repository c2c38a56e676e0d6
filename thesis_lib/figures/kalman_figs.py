"""Figures of §3.3 and §5.3: Gaussian (12), Kalman loop (13), tuning cases (32–35), bias (36).

The thesis's figures 32–36 were screenshots of the prototype's output; the recordings are
lost. They are regenerated on real data where it exists — BROAD trial 02 (myon IMU with
optical truth, CC BY 4.0) for the motion, the sunsided MPU6050/HMC5883L rest recording (the
GY-87's chips, EUPL-1.2) for noise and gyro bias — and on a seeded synthetic GY-87
(``thesis_lib.data.synthetic``, labelled synthetic) for figure 33's disturbance.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from thesis_lib.studies import kalman_tuning as T
from thesis_lib.estimators.tuning import AXES
from thesis_lib.figures._common import save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fig12", "fig13", "fig32", "fig33", "fig34", "fig35", "fig36"]

_DEG = 180.0 / np.pi
_SRC_BROAD = "real data: BROAD trial 02 (Laidig et al. 2021, CC BY 4.0)"
_SRC_REST = "real data: sunsided MPU6050 + HMC5883L at rest (EUPL-1.2)"


def _brk(y_rad):
    """Degrees with NaN inserted where a wrapped angle jumps by more than 180 deg (plotting)."""
    y = np.asarray(y_rad, float) * _DEG
    out = y.copy()
    jump = np.abs(np.diff(y)) > 180.0
    out[1:][jump] = np.nan
    return out


def fig12(mu: float = 0.0, sigma: float = 1.0) -> "Figure":
    """Figure 12: the Gaussian density of Eq 3.12 with the ±σ band (68.27 % of the area)."""
    import matplotlib.pyplot as plt
    from scipy import stats

    x = np.linspace(mu - 4 * sigma, mu + 4 * sigma, 801)
    p = np.exp(-((x - mu) ** 2) / (2 * sigma ** 2)) / (sigma * np.sqrt(2 * np.pi))   # Eq 3.12
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(x, p, color="C0", label=r"$P(x)=\frac{1}{\sigma\sqrt{2\pi}}e^{-(x-\mu)^2/2\sigma^2}$")
    band = np.abs(x - mu) <= sigma
    area = stats.norm.cdf(1) - stats.norm.cdf(-1)
    ax.fill_between(x[band], p[band], alpha=0.3, color="C0",
                    label=rf"$\mu\pm\sigma$: {100 * area:.2f} % of the area")
    ax.axvline(mu, color="k", lw=0.8, ls="--")
    ax.set_xlabel("x")
    ax.set_ylabel("P(x)")
    ax.set_title(f"Figure 12 - Gaussian distribution (Eq 3.12), mu = {mu:g}, sigma = {sigma:g}")
    ax.legend(loc="upper right")
    save(fig, "fig12")
    return fig


def fig13() -> "Figure":
    """Figure 13: the recursive Kalman algorithm (Eq 3.16–3.23) as a block diagram."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    fig, ax = plt.subplots(figsize=(9, 5.2))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 6)
    ax.axis("off")

    def box(x, y, w, h, title, lines, color):
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.08", fc=color,
                                    ec="k", lw=1.2, alpha=0.9))
        ax.text(x + w / 2, y + h - 0.3, title, ha="center", va="top", fontsize=11,
                weight="bold")
        ax.text(x + w / 2, y + h / 2 - 0.25, "\n".join(lines), ha="center", va="center",
                fontsize=10)

    def arrow(p, q, text=None, rad=0.0, tx=None):
        ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-|>", mutation_scale=16, lw=1.4,
                                     connectionstyle=f"arc3,rad={rad}", color="k"))
        if text:
            ax.text(*(tx or ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2 + 0.2)), text, ha="center",
                    fontsize=10)

    box(0.2, 4.3, 2.6, 1.4, "Initial estimate", [r"$\mathbf{x}_0,\ \mathbf{P}_0$"], "#eeeeee")
    box(3.6, 3.4, 3.0, 2.3, "1. Prediction", [
        r"$\bar{\mathbf{x}}_k=\mathbf{A}\mathbf{x}_{k-1}+\mathbf{B}\mathbf{u}_k$  (3.16)",
        r"$\bar{\mathbf{P}}_k=\mathbf{A}\mathbf{P}_{k-1}\mathbf{A}^T+\mathbf{Q}$  (3.17)"],
        "#cfe2f3")
    box(3.6, 0.3, 3.0, 2.6, "2. Update", [
        r"$\tilde{y}_k=z_k-\mathbf{H}\bar{\mathbf{x}}_k$  (3.19)",
        r"$S_k=\mathbf{H}\bar{\mathbf{P}}_k\mathbf{H}^T+R$  (3.20)",
        r"$\mathbf{K}_k=\bar{\mathbf{P}}_k\mathbf{H}^T S_k^{-1}$  (3.21)",
        r"$\mathbf{x}_k=\bar{\mathbf{x}}_k+\mathbf{K}_k\tilde{y}_k$  (3.22)",
        r"$\mathbf{P}_k=(\mathbf{I}-\mathbf{K}_k\mathbf{H})\bar{\mathbf{P}}_k$  (3.23)"],
        "#d9ead3")
    arrow((2.9, 5.0), (3.6, 4.9))
    arrow((5.1, 3.4), (5.1, 2.95))
    arrow((3.6, 1.4), (3.6, 4.3), r"$k \leftarrow k+1$", rad=-0.6, tx=(2.35, 2.8))
    ax.text(8.4, 4.85, "input $\\mathbf{u}_k$\n(gyro rate)", ha="center", fontsize=10)
    arrow((7.6, 4.6), (6.65, 4.6))
    ax.text(8.4, 2.15, "measurement $z_k$\n(acc/mag angle)", ha="center", fontsize=10)
    arrow((7.6, 1.95), (6.65, 1.95))
    ax.text(8.4, 0.55, "output $\\mathbf{x}_k$\n(angle, bias)", ha="center", fontsize=10)
    arrow((6.65, 0.9), (7.6, 0.9))
    ax.set_title("Figure 13 - Recursive Kalman algorithm (drawn from Eq 3.16-3.23)")
    save(fig, "fig13")
    return fig


def _case_figure(case: T.CaseResult, name: str, title: str, axes_shown=(0,)):
    import matplotlib.pyplot as plt

    n = len(axes_shown)
    fig, axs = plt.subplots(n, 2, figsize=(11, 3.1 * n + 0.6), squeeze=False,
                            gridspec_kw={"width_ratios": [1.7, 1]})
    for row, a in enumerate(axes_shown):
        ax = axs[row, 0]
        ax.plot(case.t, _brk(case.meas[:, a]), color="0.6", lw=0.8, label="acc/mag angle")
        ax.plot(case.t, _brk(case.truth[:, a]), color="k", lw=1.0, ls="--",
                label="optical truth")
        ax.plot(case.t, _brk(case.est[:, a]), color="C3", lw=1.4,
                label=f"Kalman (RMSE {case.rmse_window[a] * _DEG:.2f} deg)")
        ax.set_ylabel(f"{AXES[a]} (deg)")
        ax.legend(loc="best", fontsize=8)
        ax2 = axs[row, 1]
        sel = case.rest_t <= 20.0
        ax2.plot(case.rest_t[sel], _brk(case.rest_meas[sel, a]), color="0.6", lw=0.6,
                 label=f"acc/mag (std {case.rest_std_meas[a] * _DEG:.3f} deg)")
        ax2.plot(case.rest_t[sel], _brk(case.rest_est[sel, a]), color="C3", lw=1.2,
                 label=f"Kalman (std {case.rest_std[a] * _DEG:.3f} deg)")
        ax2.set_ylabel(f"{AXES[a]} at rest (deg)")
        ax2.legend(loc="best", fontsize=8)
    axs[0, 0].set_title(_SRC_BROAD, fontsize=9)
    axs[0, 1].set_title(_SRC_REST + "; std after 20 s", fontsize=9)
    axs[-1, 0].set_xlabel("t (s)")
    axs[-1, 1].set_xlabel("t (s)")
    fig.suptitle(f"{title}: sigma1 = {case.q_angle:g}, sigma2 = {case.q_gyro:g}, "
                 f"R = 0.23^2{'' if case.use_gyro else ', u_k = 0 (no gyro)'}")
    fig.tight_layout()
    save(fig, name)
    return fig


def fig32(case: T.CaseResult | None = None) -> "Figure":
    """Figure 32: Q too small (σ1 = 0.0003, σ2 = 0.003) and no gyro (u = 0), roll."""
    case = T.tuning_case("fig32") if case is None else case
    return _case_figure(case, "fig32", "Figure 32 - Q too small, without gyro")


def fig33(case: T.CaseResult | None = None, disturbed: T.DisturbanceResult | None = None,
          disturbed_3x: T.DisturbanceResult | None = None) -> "Figure":
    """Figure 33: Q too small with gyro; real roll (BROAD) and the disturbance (synthetic).

    Bottom: a seeded synthetic GY-87 (``thesis_lib.data.synthetic.figure33_motion``) with a knock at
    iteration 350, decoded with the correct gyro scale and with the sketch's 3.0× scale.
    """
    import matplotlib.pyplot as plt

    case = T.tuning_case("fig33") if case is None else case
    disturbed = T.disturbance_case("conditioning") if disturbed is None else disturbed
    disturbed_3x = T.disturbance_case("mpu6050") if disturbed_3x is None else disturbed_3x
    fig, axs = plt.subplots(3, 1, figsize=(10, 10))
    ax = axs[0]
    ax.plot(case.t, _brk(case.meas[:, 0]), color="0.6", lw=0.8, label="acc roll")
    ax.plot(case.t, _brk(case.truth[:, 0]), "k--", lw=1.0, label="optical truth")
    ax.plot(case.t, _brk(case.est[:, 0]), color="C3",
            label=f"Kalman (RMSE {case.rmse_window[0] * _DEG:.2f} deg)")
    ax.set_title(f"{_SRC_BROAD}: sigma1 = 0.0003, sigma2 = 0.003, with gyro", fontsize=9)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("roll (deg)")
    ax.legend(fontsize=8)
    for ax, d, what in ((axs[1], disturbed, "gyro decoded correctly"),
                        (axs[2], disturbed_3x, "gyro decoded with the sketch's G/2500 (3.0x)")):
        k = np.arange(d.t.size)
        ax.plot(k, _brk(d.meas[:, 0]), color="0.6", lw=0.8, label="acc roll")
        ax.plot(k, _brk(d.truth[:, 0]), "k--", lw=1.0, label="truth")
        for c, col in (("fig33", "C3"), ("fig35", "C0"), ("fig34", "C2")):
            p = T.THESIS_CASES[c]
            rec = d.recovery[c]
            rec_s = (f"back within 1 deg {rec:.2f} s after the knock" if np.isfinite(rec)
                     else "not back within 1 deg by the end")
            ax.plot(k, _brk(d.est[c][:, 0]), color=col, lw=1.2,
                    label=f"s1={p['q_angle']:g}, s2={p['q_gyro']:g}: {rec_s}")
        ax.axvline(350, color="k", lw=0.6, ls=":")
        ax.set_title(f"SYNTHETIC GY-87 (seed 2016, 20 Hz), knock at iteration 350; {what}",
                     fontsize=9)
        ax.set_xlabel("iteration")
        ax.set_ylabel("roll (deg)")
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("Figure 33 - Q too small, with gyro")
    fig.tight_layout()
    save(fig, "fig33")
    return fig


def fig34(case: T.CaseResult | None = None) -> "Figure":
    """Figure 34: Q too large (σ1 = 0.03, σ2 = 0.3), roll."""
    case = T.tuning_case("fig34") if case is None else case
    return _case_figure(case, "fig34", "Figure 34 - Q too large")


def fig35(case: T.CaseResult | None = None) -> "Figure":
    """Figure 35: the final tuning (σ1 = 0.003, σ2 = 0.03) on roll, pitch and yaw."""
    case = T.tuning_case("fig35") if case is None else case
    return _case_figure(case, "fig35", "Figure 35 - final filter", axes_shown=(0, 1, 2))


def fig36(bias: T.BiasResult | None = None) -> "Figure":
    """Figure 36: bias dynamics at rest (real MPU6050, sunsided), zero vs first-sample init."""
    import matplotlib.pyplot as plt

    b = T.bias_dynamics() if bias is None else bias
    fig, axs = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for a, col in zip(range(3), ("C0", "C1", "C2")):
        axs[0].plot(b.t, b.bias["zero"][:, a] * _DEG, color=col,
                    label=f"{AXES[a]}: zero init, settles {b.settle['zero'][a]:.1f} s")
        axs[0].plot(b.t, b.bias["first"][:, a] * _DEG, color=col, ls="--",
                    label=f"{AXES[a]}: first-sample init, {b.settle['first'][a]:.1f} s")
    axs[0].set_ylabel("bias estimate (deg/s)")
    axs[0].legend(fontsize=7, ncol=2)
    axs[0].set_title(_SRC_REST + "; thesis tuning", fontsize=9)
    for init, ls in (("zero", "-"), ("first", "--")):
        axs[1].plot(b.t, (b.rate[:, 0] - b.bias[init][:, 0]) * _DEG, ls=ls, lw=0.8,
                    label=f"gyro x - bias ({init} init)")
    axs[1].set_ylabel("rate used in prediction\n(deg/s)")
    axs[1].legend(fontsize=8)
    axs[2].plot(b.t, _brk(b.meas[:, 0]), color="0.6", lw=0.6, label="acc roll")
    axs[2].plot(b.t, _brk(b.angle["zero"][:, 0]), color="C3", label="Kalman, zero init (sketch)")
    axs[2].plot(b.t, _brk(b.angle["first"][:, 0]), color="C0", ls="--",
                label="Kalman, first-sample init (§5.3.2)")
    axs[2].set_ylabel("roll (deg)")
    axs[2].set_xlabel("t (s)")
    axs[2].legend(fontsize=8)
    fig.suptitle("Figure 36 - bias dynamics")
    fig.tight_layout()
    save(fig, "fig36")
    return fig
