"""The live prototype in a notebook cell: the firmware on an AVR emulator in the browser.

:class:`PrototypeWidget` is an `anywidget <https://anywidget.dev>`_ wrapping the bundle
``web/dist/widget.js`` (``make web``): the project's own ``firmware/build/basecomp.hex`` runs on
an emulated ATmega328P (avr8js) inside the notebook's browser tab, in a Web Worker paced to real
time, reading an emulated GY-87 with the simavr harness's sensor model (``web/src/gy87.js``
mirrors ``firmware/twin/gy87.c``; ``web/test/equivalence.test.mjs`` checks both give the same
serial bytes). The cell shows the arm in 3-D on its tilted base (three.js), sliders for the base
attitude and the pointing target, scenarios, fault switches and a serial monitor. No simavr,
gcc-avr or Linux is needed on the reader's side: only the browser.

Usage::

    from thesis_lib.classroom.webwidget import PrototypeWidget
    proto = PrototypeWidget()
    proto                                  # the live prototype
    proto.serial_write("F")                # a command, as typed into the serial monitor
    proto.set_attitude(0.2, 0.0, 0.5)      # base roll, pitch, yaw (rad)
    proto.lines[-3:]                       # what the firmware printed (filled by the browser)

Without a browser (a headless kernel, nbval) the widget is created and its messages queued,
but nothing runs: the emulation lives in the front end.
"""
from __future__ import annotations

import collections
import math
from pathlib import Path

import anywidget
import traitlets

from thesis_lib.devices.twin.harness import check_gyrocompass
from thesis_lib.paths import ROOT

__all__ = ["BUNDLE", "FAULTS", "SENSORS", "PrototypeWidget", "bundle_path", "live_prototype"]

BUNDLE: Path = ROOT / "web" / "dist" / "widget.js"
"""The front end's ES module, built by ``make web`` (``web/build.mjs``)."""
FAULTS = ("noack-mpu", "noack-hmc", "freeze-mpu", "freeze-hmc", "mag-overflow")
"""GY-87 faults of the emulated board (``firmware/twin/README.md``)."""
SENSORS = ("thesis", "datasheet", "datasheet-calibrated")
"""Sensor models of the emulated GY-87 (the page's ``#sensor-model``; the harness's
``--sensor-model thesis``, ``datasheet``, ``datasheet --calibrated``)."""


def bundle_path() -> Path:
    """The built front end; a clear error when ``make web`` has not been run."""
    if not BUNDLE.is_file():
        raise FileNotFoundError(f"{BUNDLE} is missing: build the browser prototype with `make web` "
                                "(npm ci + esbuild, web/README.md)")
    return BUNDLE


def live_prototype(seed: int = 1, **kw):
    """A :class:`PrototypeWidget`, or, while ``make web`` has not been run, ``None`` after
    printing what is missing and how to build it (a notebook cell shows the message, not a
    ``FileNotFoundError`` traceback)."""
    if not BUNDLE.is_file():
        print(f"The live prototype needs the browser build {BUNDLE.relative_to(ROOT)}, which is "
              "not there yet. Build it once with `make web` in the repository (Node.js and npm; "
              "web/README.md), then run this cell again. The rest of the notebook does not need it.")
        return None
    return PrototypeWidget(seed=seed, **kw)


class PrototypeWidget(anywidget.AnyWidget):
    """The emulated prototype (firmware, GY-87, servos, 3-D arm) live in a notebook cell.

    Parameters
    ----------
    seed : int
        Seed of the emulated sensor noise and gyro bias (as the harness's ``--seed``).
    timing : {"bus", "simavr"}
        I2C and UART timing: the real bus (100 kHz, 8N1) or simavr 1.6's (as the harness).
    sensors : {"thesis", "datasheet", "datasheet-calibrated"}
        The emulated GY-87's sensor model (the harness's ``--sensor-model`` and
        ``--calibrated``; ``web/src/gy87.js``); the page's select changes it too.
    max_lines : int
        Firmware lines kept in :attr:`lines`.
    """

    seed = traitlets.Int(1).tag(sync=True)
    timing = traitlets.Unicode("bus").tag(sync=True)
    sensors = traitlets.Unicode("thesis").tag(sync=True)

    def __init__(self, seed: int = 1, timing: str = "bus", max_lines: int = 500,
                 sensors: str = "thesis", **kw) -> None:
        if timing not in ("bus", "simavr"):
            raise ValueError(f"PrototypeWidget: timing must be 'bus' or 'simavr', got {timing!r}")
        if sensors not in SENSORS:
            raise ValueError(f"PrototypeWidget: sensors must be one of {', '.join(SENSORS)}, "
                             f"got {sensors!r}")
        if int(seed) != seed or seed < 0:
            raise ValueError(f"PrototypeWidget: seed must be a non-negative integer, got {seed!r}")
        self._esm = bundle_path().read_text()   # the module itself (a path would be sent as text)
        super().__init__(seed=int(seed), timing=timing, sensors=sensors, **kw)
        self.lines: collections.deque[str] = collections.deque(maxlen=max_lines)
        self.on_msg(self._on_front_end_msg)

    def _on_front_end_msg(self, widget, content, buffers) -> None:
        if isinstance(content, dict) and content.get("type") == "line":
            self.lines.append(str(content.get("line", "")))

    def serial_write(self, text: str) -> None:
        """Send bytes to the firmware's UART (as typed into the serial monitor, no EOL added)."""
        if not isinstance(text, str) or not text.isascii():
            raise ValueError(f"serial_write: text must be an ASCII string, got {text!r}")
        self.send({"type": "send", "text": text})

    def set_attitude(self, roll: float, pitch: float, yaw: float) -> None:
        """Hold the emulated base at (roll, pitch, yaw), radians."""
        att = [float(roll), float(pitch), float(yaw)]
        if not all(math.isfinite(a) for a in att):
            raise ValueError(f"set_attitude: angles must be finite radians, got {att}")
        self.send({"type": "attitude", "att": att})

    def fault(self, name: str, on: bool = True) -> None:
        """Switch a GY-87 fault (:data:`FAULTS`) on or off."""
        if name not in FAULTS:
            raise ValueError(f"fault: unknown fault {name!r}; one of {', '.join(FAULTS)}")
        self.send({"type": "fault", "name": name, "on": bool(on)})

    def gyrocompass(self, hz: float | None, noise_deg: float = 0.0,
                    bias_deg: float = 0.0) -> None:
        """The ship's gyrocompass on the emulated serial line, as ``Twin.gyrocompass``:
        ``$HEHDT,<deg>,T*hh`` of the true heading plus ``bias_deg`` and seeded white noise of
        ``noise_deg`` RMS, ``hz`` per emulated second (``None`` or 0: off). The firmware uses
        it after ``serial_write("H1\\n")`` (PROTOCOL.md "H and NMEA HDT")."""
        if not hz:
            self.send({"type": "gyrocompass", "hz": 0})
            return
        check_gyrocompass(hz, noise_deg, bias_deg)
        self.send({"type": "gyrocompass", "hz": float(hz), "noise": float(noise_deg),
                   "bias": float(bias_deg)})

    def reset(self) -> None:
        """Reset the MCU (a UNO's DTR): the firmware boots and prints its banner again."""
        self.send({"type": "reset"})
