"""Figure 19 — the I2C network, from a real transaction of the emulated bus.

The thesis drew a generic I2C schematic. Here the network is the one the firmware talks to
(the UNO as master on A4/A5, the MPU6050 at 0x68 and, through its bypass, the HMC5883L at
0x1E) and the bytes are the firmware's own: a capture of the emulated bus
(:func:`thesis_lib.studies.i2c_bus.capture_bus`), decoded by :mod:`thesis_lib.devices.i2c`.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from thesis_lib.devices import i2c
from thesis_lib.figures._common import save

__all__ = ["fig19"]


def _lane(ax, y, tx: i2c.Transaction, names: tuple[str, ...], max_data: int = 14) -> None:
    """One transaction as a row of boxes: S, address+R/W, A/N, bytes with their ACKs, Sr, P."""
    x = 0.0

    def box(w, text, fc, sub=None, tc="k"):
        nonlocal x
        ax.add_patch(plt.Rectangle((x, y), w, 1.0, fc=fc, ec="k", lw=0.6))
        ax.text(x + w / 2, y + 0.5, text, ha="center", va="center", fontsize=6.5, color=tc)
        if sub:
            ax.text(x + w / 2, y - 0.25, sub, ha="center", va="top", fontsize=5, rotation=90)
        x += w

    k = 0
    for tr in tx.transfers:
        box(0.7, "Sr" if tr.repeated_start else "S", "0.85")
        box(2.2, f"0x{tr.address:02X} {'R' if tr.read else 'W'}\n0x{tr.address_byte:02X}",
            "#f4c27a")
        box(0.6, "A" if tr.address_ack else "N", "#9fd39f" if tr.address_ack else "#f29b9b")
        for j, (b, a) in enumerate(zip(tr.data, tr.acks)):
            if j >= max_data:
                box(0.9, "…", "w")
                break
            label = None
            if tr.read and k < len(names):
                label = names[k]
                k += 1
            elif not tr.read and j == 0:
                label = f"→ {names[0]}" if names else None
            box(1.25, f"0x{b:02X}", "#a9c8ec" if tr.read else "#f7e3b5", sub=label)
            box(0.6, "A" if a else "N", "#9fd39f" if a else "#f29b9b")
    box(0.7, "P", "0.85")


def fig19(capture) -> Figure:
    """Figure 19 — the I2C network of the GY-87 and one loop iteration's decoded traffic.

    Parameters
    ----------
    capture : thesis_lib.studies.i2c_bus.BusCapture
        A decoded capture of the emulated bus (``capture_bus()``).

    Top left: the network (master, pull-ups, the two slaves and the bypass); top right: the
    set-up the firmware performed (register writes and identification reads, decoded);
    bottom: the two transactions of the first loop iteration — MPU6050 pointer 0x3B, repeated
    START, 14 bytes; HMC5883L pointer 0x03, repeated START, 6 bytes (X, Z, Y) — byte by byte
    with every ACK (A) and the master's final NACK (N), and the counts they carry.
    """
    loop = capture.loop
    if len(loop) < 2:
        raise ValueError("fig19: the capture holds no loop iteration (capture longer)")
    fig = plt.figure(figsize=(14, 7.2))
    ax = fig.add_axes([0.01, 0.50, 0.42, 0.42])
    ax.axis("off")
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 6)
    ax.plot([0.5, 9.5], [4.6, 4.6], color="tab:blue", lw=2)
    ax.plot([0.5, 9.5], [4.0, 4.0], color="tab:red", lw=2)
    ax.text(9.6, 4.6, "SDA", va="center", color="tab:blue", fontsize=8)
    ax.text(9.6, 4.0, "SCL", va="center", color="tab:red", fontsize=8)
    for xr, lab in ((1.2, "R SDA"), (1.8, "R SCL")):
        ax.plot([xr, xr], [5.6, 4.6 if "SDA" in lab else 4.0], color="0.4", lw=1)
        ax.text(xr, 5.7, lab, ha="center", fontsize=6)
    ax.plot([0.8, 2.2], [5.6, 5.6], color="0.4")
    ax.text(2.3, 5.6, "+5 V", fontsize=7, va="center")
    boxes = [(0.5, "Arduino UNO\nmaster (TWI)\nA4 = SDA, A5 = SCL\n100 kHz", "0.92"),
             (4.0, "MPU6050\n0x68\naccel + gyro", "#d6e6f5"),
             (7.0, "HMC5883L\n0x1E\nmagnetometer\n(bypass: INT_PIN_CFG = 0x02)", "#e8dcf3")]
    for x, text, fc in boxes:
        ax.add_patch(plt.Rectangle((x, 0.6), 2.4, 2.4, fc=fc, ec="k"))
        ax.text(x + 1.2, 1.8, text, ha="center", va="center", fontsize=7)
        ax.plot([x + 0.8, x + 0.8], [3.0, 4.6], color="tab:blue", lw=1)
        ax.plot([x + 1.6, x + 1.6], [3.0, 4.0], color="tab:red", lw=1)
    ax.set_title("Fig. 19 — the I2C network of the prototype (GY-87 on the UNO)", fontsize=10)
    # set-up table
    ax2 = fig.add_axes([0.47, 0.50, 0.52, 0.42])
    ax2.axis("off")
    rows = []
    for a in capture.setup:
        vals = " ".join(f"{v:02X}" for v in a.values)
        if a.kind == "read" and a.device == "HMC5883L":
            vals += f" ('{''.join(chr(v) for v in a.values)}')"
        rows.append([f"{a.t * 1e3:.2f}", a.device, a.kind, f"0x{a.register:02X} {a.names[0]}",
                     vals, "yes" if a.acked else "NO"])
    tab = ax2.table(cellText=rows, colLabels=["t (ms)", "chip", "access", "register",
                                              "bytes (hex)", "ACKed"], loc="upper center",
                    cellLoc="left")
    tab.auto_set_font_size(False)
    tab.set_fontsize(7)
    tab.scale(1.0, 1.15)
    ax2.set_title("set-up performed by the firmware after the handshake (decoded)", fontsize=9)
    # byte lanes
    ax3 = fig.add_axes([0.01, 0.04, 0.98, 0.40])
    ax3.axis("off")
    for row, acc in enumerate(loop[:2]):
        tx = capture.transaction_of(acc)
        y = 3.9 - row * 3.9
        _lane(ax3, y, tx, acc.names)
        counts = i2c.sample_counts(acc)
        ax3.text(0, y + 1.25, f"{acc.device}: t = {tx.t_start * 1e3:.3f} ms, "
                 f"{(tx.t_stop - tx.t_start) * 1e6:.0f} µs on the emulated bus; counts "
                 + ", ".join(f"{k} {v}" for k, v in counts.items()), fontsize=7.5)
    ax3.set_xlim(-0.2, 36)
    ax3.set_ylim(-2.0, 5.3)
    fig.text(0.01, 0.005, "Decoded from the firmware's own traffic on the emulated bus "
             "(simavr TWI messages, `twin --i2c-log`); simavr models bytes, not SCL/SDA edges, "
             "and times a bit as 1 µs (a real 100 kHz bus is ~10× slower).", fontsize=7)
    save(fig, "fig19")
    return fig
