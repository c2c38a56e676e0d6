"""Figures of notebook 09 (the ship at sea). Each function only draws what it is given (computed
by :mod:`thesis_lib.core.satellite`, :mod:`thesis_lib.data.sea`, :mod:`thesis_lib.studies.sea_pointing`)
and saves ``figures/<name>.png``."""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.figures._common import save

__all__ = ["fig1_frames", "fig_look_angles_map", "fig_sea_spectrum", "fig_ship_motion",
           "fig_sea_pointing", "fig_lever_arm", "fig_sea_pointing_6dof"]


def fig1_frames(azimuth_deg: float, elevation_deg: float, declination_deg: float,
                name: str = "fig1_ship_frames"):
    """Figure 1 redrawn: the horizontal–topocentric frame (east, north, up) with the look
    angles A_z, E_l, and the thesis's world frame (x magnetic north, y west, z up) rotated by
    the declination; the arm's yaw is counter-clockwise from x."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    az, el, dec = (math.radians(v) for v in (azimuth_deg, elevation_deg, declination_deg))
    # ENU axes
    for v, lab, c in (((1, 0, 0), "east", "0.4"), ((0, 1, 0), "north (true)", "0.4"),
                      ((0, 0, 1), "up = z", "k")):
        ax.quiver(0, 0, 0, *v, color=c, arrow_length_ratio=0.08)
        ax.text(*(1.1 * np.array(v)), lab, color=c)
    # thesis frame: x magnetic north (declination east of true north), y west
    xm = (math.sin(dec), math.cos(dec), 0)
    ym = (-math.cos(dec), math.sin(dec), 0)
    ax.quiver(0, 0, 0, *xm, color="tab:blue", arrow_length_ratio=0.08)
    ax.text(*(1.15 * np.array(xm)), "x (magnetic north)", color="tab:blue")
    ax.quiver(0, 0, 0, *ym, color="tab:blue", arrow_length_ratio=0.08)
    ax.text(*(1.15 * np.array(ym)), "y (west)", color="tab:blue")
    # satellite direction
    s = (math.cos(el) * math.sin(az), math.cos(el) * math.cos(az), math.sin(el))
    ax.quiver(0, 0, 0, *s, color="tab:red", arrow_length_ratio=0.08, linewidth=2)
    ax.text(*(1.08 * np.array(s)), "satellite", color="tab:red")
    ax.plot([0, s[0]], [0, s[1]], [0, 0], "r:", lw=1)
    ax.plot([s[0], s[0]], [s[1], s[1]], [0, s[2]], "r:", lw=1)
    a = np.linspace(0, az, 60)
    ax.plot(0.45 * np.sin(a), 0.45 * np.cos(a), 0 * a, color="tab:green")
    ax.text(0.5 * math.sin(az / 2), 0.5 * math.cos(az / 2), 0, f"A_z = {azimuth_deg:.1f}°",
            color="tab:green")
    e = np.linspace(0, el, 30)
    ax.plot(0.6 * np.cos(e) * math.sin(az), 0.6 * np.cos(e) * math.cos(az), 0.6 * np.sin(e),
            color="tab:purple")
    ax.text(0.65 * math.sin(az), 0.65 * math.cos(az), 0.35, f"E_l = {elevation_deg:.1f}°",
            color="tab:purple")
    ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(0, 1), xticks=[], yticks=[], zticks=[])
    ax.set_title("Figure 1: horizontal–topocentric frame and the thesis's world frame")
    save(fig, name)
    return fig


def fig_look_angles_map(lon_deg, lat_deg, elevation_deg, stations: dict, sat_lon_deg: float,
                        name: str = "fig_look_angles"):
    """Elevation of a geostationary satellite over a longitude–latitude grid (the 0° contour
    is the edge of visibility), with named stations ``{name: (lat, lon, az, el)}``."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.6))
    el = np.asarray(elevation_deg)
    cs = ax.contourf(lon_deg, lat_deg, np.where(el > 0, el, np.nan), levels=np.arange(0, 91, 10),
                     cmap="viridis")
    ax.contour(lon_deg, lat_deg, el, levels=[0], colors="k", linewidths=1.2)
    fig.colorbar(cs, ax=ax, label="elevation (°)")
    ax.axvline(sat_lon_deg, color="tab:red", ls="--", lw=1)
    for label, (la, lo, az, e) in stations.items():
        ax.plot(lo, la, "o", color="tab:red" if e > 0 else "0.5")
        ax.annotate(f"{label}\nA_z {az:.0f}°, E_l {e:.0f}°", (lo, la), textcoords="offset points",
                    xytext=(4, 4), fontsize=8)
    ax.set(xlabel="longitude (°)", ylabel="latitude (°)", xlim=(-180, 180), ylim=(-90, 90),
           title=f"Look angles to a geostationary satellite at {abs(sat_lon_deg):g}° "
                 f"{'W' if sat_lon_deg < 0 else 'E'} (black: horizon)")
    save(fig, name, vector=False)
    return fig


def fig_sea_spectrum(f, spectra: dict, f_welch=None, p_welch=None,
                     name: str = "fig_sea_spectrum"):
    """Wave spectra ``{label: S(f)}`` and, optionally, the Welch estimate of one generated
    record."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    for label, s in spectra.items():
        ax.plot(f, s, label=label)
    if f_welch is not None:
        ax.plot(f_welch, p_welch, "k.", ms=3, label="Welch of a generated record")
    ax.set(xlabel="frequency (Hz)", ylabel="S(f) (m²/Hz)", xlim=(0, 0.4),
           title="JONSWAP spectra of sea states 2–6 (synthetic record: seeded)")
    ax.legend(fontsize=8)
    save(fig, name, vector=False)
    return fig


def fig_ship_motion(t, eta, attitude_rad, title: str = "", name: str = "fig_ship_motion"):
    """Wave elevation and the ship's roll, pitch, yaw deviation over time."""
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(4, 1, sharex=True, figsize=(8, 6.5))
    axs[0].plot(t, eta, color="tab:blue")
    axs[0].set_ylabel("η (m)")
    att = np.degrees(np.asarray(attitude_rad))
    yaw = np.degrees(np.unwrap(np.radians(att[:, 2])))
    for ax, y, lab in zip(axs[1:], (att[:, 0], att[:, 1], yaw - yaw.mean()),
                          ("roll (°)", "pitch (°)", "yaw − mean (°)")):
        ax.plot(t, y, lw=0.8)
        ax.set_ylabel(lab)
    axs[-1].set_xlabel("t (s)")
    axs[0].set_title(title or "generated ship motion (synthetic, seeded)")
    save(fig, name, vector=False)
    return fig


def fig_sea_pointing(rows: list[dict], half_beam_deg: float, name: str = "sea_pointing"):
    """The results table: RMS / 95th-percentile error and time in the beam per strategy and
    sea state."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    strategies = list(dict.fromkeys(r["strategy"] for r in rows))
    for s in strategies:
        rr = sorted((r for r in rows if r["strategy"] == s), key=lambda r: r["sea_state"])
        ss = [r["sea_state"] for r in rr]
        line, = a1.plot(ss, [r["rms_deg"] for r in rr], "o-", label=f"{s} RMS")
        a1.plot(ss, [r["p95_deg"] for r in rr], "s--", color=line.get_color(), alpha=0.6,
                label=f"{s} 95 %")
        a2.plot(ss, [100 * r["in_beam"] for r in rr], "o-", color=line.get_color(), label=s)
    a1.axhline(half_beam_deg, color="k", lw=0.8, ls=":")
    a1.text(2, half_beam_deg * 1.05, "half 3 dB beamwidth", fontsize=8)
    a1.set(xlabel="sea state (WMO code)", ylabel="pointing error (°)", yscale="log",
           title="pointing error")
    a2.set(xlabel="sea state (WMO code)", ylabel="time in the beam (%)", ylim=(0, 102),
           title=f"satellite within ±{half_beam_deg:.2f}°")
    a1.legend(fontsize=7)
    a2.legend(fontsize=8)
    save(fig, name, vector=False)
    return fig


def fig_lever_arm(t, roll_true_rad, tilt_roll_rad: dict, rms_deg: dict, title: str = "",
                  name: str = "fig_sea_lever_arm"):
    """Why an accelerometer lies at sea: the roll an accelerometer "sees" (the tilt of the
    specific force, ``atan2(f_y, f_z)``) against the true roll, for sensors at several heights
    above the motion centre (``tilt_roll_rad``: {height_m: array}), and the RMS of the
    difference per height (``rms_deg``)."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [3, 1]})
    a1.plot(t, np.degrees(roll_true_rad), "k", lw=2, label="true roll")
    for h, tilt in tilt_roll_rad.items():
        a1.plot(t, np.degrees(tilt), lw=0.9, label=f"accelerometer tilt, sensor {h:g} m up")
    a1.set(xlabel="t (s)", ylabel="roll (°)", title=title or "what the accelerometer says")
    a1.legend(fontsize=7, loc="upper right")
    hs = list(rms_deg)
    a2.bar([f"{h:g} m" for h in hs], [rms_deg[h] for h in hs], color="tab:red")
    a2.set(xlabel="sensor height above the motion centre", ylabel="RMS tilt error (°)",
           title="gravity is not where it seems")
    save(fig, name, vector=False)
    return fig


def fig_sea_pointing_6dof(rows: list[dict], half_beam_deg: float,
                          name: str = "sea_pointing_6dof"):
    """Time in the beam against the sensor's mount height, one line per sea case, strategy,
    estimator and heading source (rows of :func:`thesis_lib.studies.sea_pointing.study`)."""
    import matplotlib.pyplot as plt

    cases = list(dict.fromkeys(r["sea_state"] for r in rows))
    fig, axes = plt.subplots(1, len(cases), figsize=(3.2 * len(cases), 3.6), sharey=True,
                             squeeze=False)
    for ax, case in zip(axes[0], cases):
        sel = [r for r in rows if r["sea_state"] == case]
        for key in dict.fromkeys((r["strategy"], r["estimator"], r.get("heading", "-"))
                                 for r in sel):
            rr = sorted((r for r in sel
                         if (r["strategy"], r["estimator"], r.get("heading", "-")) == key),
                        key=lambda r: r["mount_height_m"])
            lab = (key[0] if key[1] == "-" else f"{key[0]}, {key[1]}"
                   + (", gyrocompass" if key[2] == "gyrocompass" else ""))
            ax.plot([r["mount_height_m"] for r in rr], [100 * r["in_beam"] for r in rr], "o-",
                    label=lab)
        ax.axhline(95, color="k", lw=0.8, ls=":")
        ax.set(xlabel="mount height (m)", title=f"sea state {case}" if case != "envelope"
               else "datasheet envelope", ylim=(0, 102))
    axes[0][0].set_ylabel(f"time within ±{half_beam_deg:.2f}° (%)")
    axes[0][-1].legend(fontsize=7)
    save(fig, name, vector=False)
    return fig
