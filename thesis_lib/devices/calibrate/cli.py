"""The command line of the board calibration: ``python -m thesis_lib.calibrate {level,magnetometer}``.

Opens the board (``--port``, default ``$THESIS_PORT`` or the emulated board) with
:class:`thesis_lib.devices.prototype.Prototype`, runs
:func:`thesis_lib.devices.calibrate.calibrate_level` or
:func:`~thesis_lib.devices.calibrate.calibrate_magnetometer`, prints the result and where it
was written. Exit status 2 with a one-line ``error:`` message when the board or the record
cannot give a calibration.
"""
from __future__ import annotations

import argparse
import os
import sys

from thesis_lib.data.conditioning import CalibrationError
from thesis_lib.devices.calibrate import calibrate_level, calibrate_magnetometer
from thesis_lib.devices.prototype import Prototype, PrototypeError

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """``python -m thesis_lib.calibrate {level,magnetometer} --port P [--seconds S]``."""
    ap = argparse.ArgumentParser(prog="python -m thesis_lib.calibrate",
                                 description="Calibrate a board and keep the calibration on it.")
    sub = ap.add_subparsers(dest="what", required=True)
    for name, default_s, helptext in (
            ("level", 4.0, "board level and still: gyro bias and accelerometer offsets"),
            ("magnetometer", 60.0, "turn the board through every heading and tilt: hard and "
                                   "soft iron")):
        p = sub.add_parser(name, help=helptext)
        p.add_argument("--port", default=os.environ.get("THESIS_PORT", "emulated"),
                       help="serial port of the board (default $THESIS_PORT, else the emulated "
                            "board)")
        p.add_argument("--seconds", type=float, default=default_s,
                       help=f"recording length (default {default_s:g} s)")
        p.add_argument("--json", default="calibration.json",
                       help="JSON file for the result (default calibration.json)")
        p.add_argument("--no-store", action="store_true",
                       help="use the result now but do not keep it in the board's EEPROM")
    a = ap.parse_args(argv)
    try:
        with Prototype.open(port=a.port) as proto:
            if a.what == "level":
                print("keep the board level and still ...", flush=True)
                res = calibrate_level(proto, a.seconds, a.json, store=not a.no_store)
            else:
                print(f"turn the board slowly through every heading and tilt for {a.seconds:g} s "
                      f"...", flush=True)
                res = calibrate_magnetometer(proto, a.seconds, a.json, store=not a.no_store)
    except (CalibrationError, PrototypeError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(res)
    print(f"written to the board{'' if a.no_store else ' (EEPROM)'} and to {res.json_path}")
    return 0


