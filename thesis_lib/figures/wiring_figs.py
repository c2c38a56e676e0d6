"""The wiring diagram of a prototype built on the desk: UNO R3, GY-87, three HS-422 servos and
their own supply, drawn from the firmware's pin table (Figure 15's
:data:`thesis_lib.core.hardware.UNO_PIN_USE`).

:func:`wiring_diagram` draws every connection of :data:`WIRES`; each wire's UNO end is a pin of
the pin table (checked, so the drawing cannot name a pin the firmware does not use) and its
label is the table's description. The servos take their power from a separate 5–6 V supply of
at least 2 A whose ground is joined to the UNO's: three HS-422 (up to ~0.8 A each when they
stall or start together) brown out the UNO's USB 5 V, which resets the board mid-motion.
"""
from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from thesis_lib.core import hardware as hw

__all__ = ["WIRES", "SERVO_SUPPLY", "wiring_diagram"]

SERVO_SUPPLY = "5–6 V, ≥ 2 A servo supply"
"""What powers the servos (never the UNO's 5 V pin)."""

WIRES: tuple[tuple[str, str, str, str], ...] = (
    # (UNO pin or "supply+"/"supply-", device, device pin, colour)
    ("A4", "GY-87", "SDA", "tab:blue"),
    ("A5", "GY-87", "SCL", "tab:cyan"),
    ("5V", "GY-87", "VCC", "tab:red"),
    ("GND", "GY-87", "GND", "k"),
    ("D9", "servo 1", "signal", "tab:orange"),
    ("D10", "servo 2", "signal", "tab:orange"),
    ("D11", "servo 3", "signal", "tab:orange"),
    ("GND", "supply", "−", "k"),
)
"""The UNO's wires: pin, device, device terminal, colour (the servo power is drawn apart)."""


def wiring_diagram(pin_use: Mapping[str, str] | None = None,
                   magnetometer: str = "HMC5883L or QMC5883L") -> Figure:
    """Draw the wiring of the prototype (UNO R3 + GY-87 + 3 × HS-422 + servo supply).

    Parameters
    ----------
    pin_use : mapping, optional
        The UNO's pin table (default :data:`thesis_lib.core.hardware.UNO_PIN_USE`, Figure 15's).
    magnetometer : str
        What the GY-87's box names as its magnetometer.

    Raises
    ------
    ValueError
        A wire of :data:`WIRES` ends at a pin the table does not list.
    """
    use = dict(hw.UNO_PIN_USE if pin_use is None else pin_use)
    missing = sorted({w[0] for w in WIRES} - set(use))
    if missing:
        raise ValueError(f"wiring_diagram: the pin table has no {missing} (pins the firmware "
                         f"uses: {sorted(use)})")
    fig, ax = plt.subplots(figsize=(11, 6.2))
    ax.set_xlim(0, 110)
    ax.set_ylim(-1, 62)
    ax.axis("off")

    def box(x, y, w, h, title, fc):
        ax.add_patch(plt.Rectangle((x, y), w, h, fc=fc, ec="k", lw=1.2))
        ax.text(x + w / 2, y + h - 1.5, title, ha="center", va="top", fontsize=9, weight="bold")

    box(4, 8, 30, 46, "Arduino UNO R3", "#cfe3f1")
    box(62, 38, 26, 17, "GY-87", "#d9ead3")
    ax.text(75, 47.5, f"MPU6050 (0x68)\n{magnetometer}", ha="center", va="top", fontsize=7)
    servo_y = {"servo 1": 26.0, "servo 2": 17.0, "servo 3": 8.0}
    for name, y in servo_y.items():
        box(62, y - 3, 16, 7, f"{name} HS-422", "#fce5cd")
    box(90, 6, 18, 24, "servo supply", "#f4cccc")
    ax.text(99, 20, SERVO_SUPPLY.replace(", ", "\n"), ha="center", va="center", fontsize=7)
    # UNO pins down its right edge, in the order of the wires
    uno_y, y = {}, 50.0
    for pin, _, _, _ in WIRES:
        if pin not in uno_y:
            uno_y[pin] = y
            ax.plot([34], [y], "s", color="gold", mec="k", ms=5)
            ax.text(33, y, f"{pin}  ", ha="right", va="center", fontsize=7)
            ax.text(5, y, use[pin], ha="left", va="center", fontsize=6, color="0.25")
            y -= 5.0
    dev_y = {("GY-87", "SDA"): 52.0, ("GY-87", "SCL"): 49.0, ("GY-87", "VCC"): 43.0,
             ("GY-87", "GND"): 40.0, ("supply", "−"): 9.0}
    for name, yy in servo_y.items():
        dev_y[(name, "signal")] = yy - 1.0
    for pin, dev, term, col in WIRES:
        x1 = 62.0 if dev != "supply" else 90.0
        y0, y1 = uno_y[pin], dev_y[(dev, term)]
        xm = 40.0 + 2.5 * list(uno_y).index(pin)
        if dev == "supply":                  # under the servos, then up into the supply
            ax.plot([34, xm, xm, 86, 86, x1], [y0, y0, 3.0, 3.0, y1, y1], color=col, lw=1.4)
        else:
            ax.plot([34, xm, xm, x1], [y0, y0, y1, y1], color=col, lw=1.4)
        ax.text(x1 + 0.6, y1, term, va="center", fontsize=6)
    # servo power: each servo's red and brown wires to the supply; common ground to the UNO
    for name, yy in servo_y.items():
        ax.plot([78, 94, 94], [yy + 1.0, yy + 1.0, 30], color="tab:red", lw=1.2)
        ax.plot([78, 96, 96], [yy - 1.0, yy - 1.0, 30], color="0.35", lw=1.2)
    ax.text(80, 32.5, "servo + (red) and − (brown) to the supply, NOT to the UNO's 5 V",
            fontsize=7, color="tab:red")
    ax.text(4, 0.5, "common ground: the supply's − joins the UNO's GND (else the servo "
                    "signals have no reference). USB to the PC: power and serial (9600 8N1).",
            fontsize=7)
    ax.set_title("Wiring of the prototype (pins from the firmware's pin table, Figure 15)",
                 fontsize=10)
    return fig
