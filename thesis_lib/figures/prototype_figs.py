"""Figures of §4.2.2 and §4.3: servo PWM timing (Figure 17) and the pointing process (Figure 21).

The thesis's Figure 17 is a generic servo-timing drawing taken from seattlerobotics.org (pulses
of about 1, 1.5 and 2 ms every 20 ms); here it is drawn from the pulses the firmware actually
generates, decoded on the emulated prototype. Figure 21 is a block diagram in the thesis;
here it is the host-in-the-loop architecture with the durations measured on the emulated
prototype, and a timeline of one cycle.

Also here (not thesis figures, not in ``__all__``): :func:`plot_hil_run` (Case II on the
emulated prototype) and :func:`plot_table6`.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from thesis_lib.studies.hil import cycle_budget
from thesis_lib.devices.twin import BYTE_S_SIM
from thesis_lib.figures._common import save

__all__ = ["fig17", "fig21"]

CH_COLORS = ("tab:blue", "tab:orange", "tab:green")


def _pulse_formula(theta_deg):
    val = np.clip(np.trunc(np.asarray(theta_deg, dtype=float)), -90, 90)
    return 544 + np.floor((90 - val) * 1856 / 180)


def fig17(data: dict):
    """Figure 17 — servo position control by PWM, from the decoded pulses of the firmware.

    (a) the three pulse trains (pins 9, 10, 11) over two 20 ms frames: the firmware's Timer1
    driver starts each pulse when the previous one ends; (b) the decoded pulse width of every
    frame against the commanded joint angle, with the Arduino convention
    ``544 + (90 − int θ)·1856/180`` µs (the thesis's sketch maps joint θ to servo position
    ``90 − θ`` and calls ``Servo.write``).

    ``data`` is what :func:`thesis_lib.studies.hil.servo_sweep` returns (it runs the
    emulated prototype; this function only draws).
    """
    log, sweep = data["log"], data["sweep"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1.4, 1]})
    # (a) waveform: two frames in the middle of the hold of a mid-sweep angle
    th, t0, t1 = sweep[len(sweep) // 2]
    sel1 = (log["servo"] == 1) & (log["t"] > t0)
    start = log["t"][sel1][0]
    for ch in (1, 2, 3):
        s = (log["servo"] == ch) & (log["t"] >= start - 1e-4) & (log["t"] < start + 0.04)
        tt, ww = log["t"][s], log["width_us"][s]
        x, y = [0.0], [0.0]
        for tr, w in zip(tt, ww):
            a = (tr - start) * 1e3
            x += [a, a, a + w / 1e3, a + w / 1e3]
            y += [0, 1, 1, 0]
        x.append(40.0)
        y.append(0)
        off = (3 - ch) * 1.5
        ax1.plot(x, np.array(y) + off, color=CH_COLORS[ch - 1], drawstyle="default")
        ax1.text(-0.8, off + 0.35, f"pin {8 + ch}\nθ{ch}", ha="right", va="center", fontsize=8)
        if len(ww):
            ax1.annotate(f"{ww[0]:.0f} µs", ((tt[0] - start) * 1e3 + ww[0] / 2e3, off + 1.05),
                         ha="center", fontsize=8)
    ax1.annotate("", xy=(20, 4.6), xytext=(0, 4.6), arrowprops=dict(arrowstyle="<->"))
    ax1.text(10, 4.75, "20 ms frame (50 Hz)", ha="center", fontsize=9)
    ax1.set_xlim(-3, 41)
    ax1.set_ylim(-0.3, 5.2)
    ax1.set_yticks([])
    ax1.set_xlabel("time from frame start (ms)")
    ax1.set_title(f"(a) decoded pulse trains, command θ = ({th:g}, {-th / 2:g}, {th / 3:g})°",
                  fontsize=10)
    # (b) width vs command
    cmd, wid = [], []
    for th, a, b in sweep:
        for ch, c in zip((1, 2, 3), (th, -th / 2, th / 3)):
            s = (log["servo"] == ch) & (log["t"] > a) & (log["t"] < b)
            cmd += [c] * int(s.sum())
            wid += list(log["width_us"][s])
    grid = np.linspace(-90, 90, 361)
    ax2.plot(grid, _pulse_formula(grid), color="0.6", lw=2.5,
             label="544 + (90 − int θ)·1856/180 µs")
    ax2.plot(cmd, wid, "k.", ms=4, label=f"decoded frames (n = {len(wid)})")
    ax2.axhspan(1000, 2000, color="tab:purple", alpha=0.08, label="1–2 ms (thesis's Fig 17 source)")
    ax2.set_xlabel("commanded joint angle θ (deg)")
    ax2.set_ylabel("pulse width (µs)")
    ax2.set_title("(b) pulse width vs joint angle", fontsize=10)
    ax2.legend(fontsize=8, loc="upper right")
    fig.suptitle("Figure 17 — HS-422 position control by PWM (emulated prototype, real firmware)",
                 fontsize=11)
    fig.tight_layout()
    save(fig, "fig17")
    return fig


def fig21(run, profile, *, read_chars: int = 44, u_chars: int = 18, ack_chars: int = 13):
    """Figure 21 — the process of automatic pointing (§4.3), with measured durations.

    Left: the host-in-the-loop architecture (GY-87 → Arduino: Eq 3.6/3.7/3.11, three Kalman
    filters → 9600-baud serial → host: IK → serial → Arduino → three servos). Right: one
    cycle as a timeline: the firmware's 20 ms loop split by phase (GPIOR0 markers) and the
    host's read / IK / send round trips (medians of ``run.cycles``), with the characters'
    wire time at 9600 baud. ``run`` (a :class:`thesis_lib.studies.hil.HILRun`, or anything
    with ``cycles``) and ``profile`` come from the emulated prototype, e.g.
    :func:`thesis_lib.studies.hil.pointing_cycles`; this function only draws.
    """
    b = cycle_budget(run, profile)
    host, fw = b["host"], b["firmware_ms"]
    fig = plt.figure(figsize=(12, 4.6))
    ax = fig.add_axes([0.01, 0.05, 0.38, 0.85])
    ax.axis("off")
    boxes = {"GY-87\nMPU6050 + HMC5883L": (0.02, 0.72), "Arduino UNO (firmware)\nEq 3.6, 3.7, 3.11\n3 Kalman filters": (0.02, 0.36),
             "Host (Python; MATLAB\nin the thesis)\ninverse kinematics §2.5.3": (0.58, 0.36),
             "3 × HS-422 servos\npins 9, 10, 11": (0.02, 0.02)}
    for text, (x, y) in boxes.items():
        ax.add_patch(plt.Rectangle((x, y), 0.38, 0.24, fill=True, fc="0.95", ec="k"))
        ax.text(x + 0.19, y + 0.12, text, ha="center", va="center", fontsize=8)
    arrow = dict(arrowstyle="->", lw=1.2)
    ax.annotate("", xy=(0.21, 0.60), xytext=(0.21, 0.72), arrowprops=arrow)
    ax.text(0.23, 0.655, f"I2C, {fw.get('sensors', 0):.2f} ms*", fontsize=7)
    ax.annotate("", xy=(0.58, 0.53), xytext=(0.40, 0.53), arrowprops=arrow)
    ax.text(0.41, 0.56, f"reply, {read_chars} chars\nread {host['read'] * 1e3:.0f} ms",
            fontsize=7)
    ax.annotate("", xy=(0.40, 0.42), xytext=(0.58, 0.42), arrowprops=arrow)
    ax.text(0.41, 0.30, f"U θ1 θ2 θ3, {u_chars} chars\nsend {host['send'] * 1e3:.0f} ms",
            fontsize=7)
    ax.annotate("", xy=(0.21, 0.26), xytext=(0.21, 0.36), arrowprops=arrow)
    ax.text(0.23, 0.30, "PWM 50 Hz", fontsize=7)
    ax.text(0.77, 0.66, f"IK {host['ik'] * 1e3:.2f} ms", fontsize=8, ha="center")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_title("host-in-the-loop architecture (thesis §4.3)", fontsize=10)
    # timeline
    ax2 = fig.add_axes([0.50, 0.17, 0.48, 0.69])
    t = 0.0
    names = ("sensors", "attitude", "filters", "serial", "idle")
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red", "0.85")
    for n, c in zip(names, colors):
        d = fw.get(n, 0.0)
        ax2.barh(2, d, left=t, color=c, ec="k", lw=0.3, label=f"{n} {d:.2f} ms")
        t += d
    ax2.legend(loc="upper right", fontsize=7, title="firmware loop (GPIOR0 phases)",
               title_fontsize=7, ncol=2)
    segs = [("request + wait for loop", host["read"] - read_chars * BYTE_S_SIM, "0.7"),
            (f"reply ({read_chars} chars)", read_chars * BYTE_S_SIM, "tab:purple"),
            ("IK", host["ik"], "tab:brown"),
            (f"U ({u_chars} chars)", u_chars * BYTE_S_SIM, "tab:cyan"),
            ("wait for loop + ack", max(host["send"] - u_chars * BYTE_S_SIM, 0.0), "0.7")]
    t = 0.0
    for i, (n, d, c) in enumerate(segs):
        d *= 1e3
        ax2.barh(1, d, left=t, color=c, ec="k", lw=0.3)
        ax2.text(t + d / 2, 1 + (0.32 if i % 2 else -0.32), f"{n}\n{d:.1f} ms", ha="center",
                 va="center", fontsize=7)
        t += d
    ax2.barh(0, 20.0, left=t, color="0.9", ec="k", lw=0.3, hatch="//")
    ax2.text(t + 10, 0, "next servo frame\n(≤ 20 ms)", ha="center", va="center", fontsize=7)
    ax2.set_yticks([2, 1, 0], ["firmware", "host", "servo"])
    ax2.set_ylim(-0.6, 3.2)
    ax2.set_xlabel("ms")
    ax2.set_title(f"one cycle: host total {host['total'] * 1e3:.0f} ms (median, "
                  f"{host.get('clock', 'wall')} clock), firmware loop "
                  f"{b['loop_ms']:.1f} ms", fontsize=10)
    fig.text(0.50, 0.005, "* simavr 1.6 times an I2C bit as 1 µs (~10× a 100 kHz bus) and a UART "
             "byte as 11 bits (1.14 ms;\n  a real UART takes 1.04 ms): the sensor reads take "
             "longer and the serial replies ~9 % less on the real board.", fontsize=7)
    fig.suptitle("Figure 21 — process of automatic pointing, measured on the emulated prototype",
                 fontsize=11)
    save(fig, "fig21")
    return fig


def plot_hil_run(run, title: str = "Case II on the emulated prototype (host in the loop)"):
    """Base attitude, joints and pointing error of a :class:`thesis_lib.studies.hil.HILRun`."""
    fig, axs = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    t = run.t - run.t[0]
    for i, n in ((2, "yaw"), (1, "pitch"), (0, "roll")):
        axs[0].plot(t, np.degrees(run.base[:, i]), label=f"base {n}")
    axs[0].set_ylabel("base (deg)")
    axs[0].legend(fontsize=8, ncol=3)
    for i in range(3):
        axs[1].plot(t, np.degrees(run.joints[:, i]), color=CH_COLORS[i], label=f"θ{i + 1} (servo)")
    axs[1].set_ylabel("joints (deg)")
    axs[1].legend(fontsize=8, ncol=3)
    axs[2].plot(t, np.degrees(run.error), "k", label="emulated prototype")
    axs[2].plot(t, np.degrees(run.ideal_error), color="0.6",
                label="instantaneous host (closed-form IK on the true base, int() as the sketch)")
    axs[2].set_ylabel("pointing error (deg)")
    axs[2].set_xlabel("time (s)")
    axs[2].legend(fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def plot_table6(rows):
    """Pointing of each Table 6 pose: the emulated run vs the thesis's joints (both by FK)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([r["yaw_e"] for r in rows], [r["pitch_e"] for r in rows], "o", label="emulated prototype")
    ax.plot([r["thesis_yaw_e"] for r in rows], [r["thesis_pitch_e"] for r in rows], "s",
            mfc="none", label="Table 6 joints")
    for r in rows:
        ax.annotate(str(r["pose"]), (r["yaw_e"], r["pitch_e"]), textcoords="offset points",
                    xytext=(5, 3), fontsize=8)
    ax.plot(0, 60, "k+", ms=14, label="target (0°, 60°)")
    ax.set_xlabel("Yaw_e (deg)")
    ax.set_ylabel("Pitch_e, elevation (deg)")
    ax.legend(fontsize=8)
    ax.set_title("Table 6 poses: end-effector pointing by forward kinematics", fontsize=10)
    return fig
