"""``python -m thesis_lib.twin``: start the emulated prototype, print its serial port, and
pass control commands typed on standard input to the harness."""
from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from thesis_lib.devices.twin.harness import SERVO_TAU_S, Twin, TwinError, build

def main(argv: list[str] | None = None) -> int:
    """``python -m thesis_lib.twin``: start the emulated prototype and print its port."""
    ap = argparse.ArgumentParser(
        prog="python -m thesis_lib.twin",
        description="Run the emulated prototype (firmware ELF on simavr + emulated GY-87). "
                    "Prints the serial port; then type control commands: "
                    "'set ROLL PITCH YAW' (degrees), 'fault NAME on|off', 'servo', 'profile', "
                    "'truth' (actual joints, true pointing error), 'target YAW ELEV', 'quit'.")
    ap.add_argument("--firmware", help="firmware ELF (default firmware/build/basecomp.elf)")
    ap.add_argument("--servo-log", help="file for the decoded servo angles")
    ap.add_argument("--scenario", help="base trajectory file: rows 't roll pitch yaw' (s, deg), "
                    "or 10 columns adding 'fx fy fz' (m/s^2) 'wx wy wz' (rad/s): six degrees "
                    "of freedom (python -m thesis_lib.data.sea --lever-arm)")
    ap.add_argument("--sensor-model", choices=("thesis", "datasheet"), default="thesis",
                    help="thesis (default) or datasheet: MPU6050/HMC5883L noise densities, gyro "
                         "bias walk, accelerometer offsets, hull iron")
    ap.add_argument("--calibrated", action="store_true",
                    help="with --sensor-model datasheet: no accelerometer offsets, no hull iron")
    ap.add_argument("--attitude", default="0,0,0", help="initial ROLL,PITCH,YAW in degrees")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fast", action="store_true", help="run as fast as possible (not real time)")
    ap.add_argument("--link", help="also make this symlink to the serial port")
    ap.add_argument("--fault", action="append", default=[], help="fault active from the start")
    ap.add_argument("--duration", type=float, help="stop after this many wall seconds")
    ap.add_argument("--quiet", action="store_true", help="do not print servo changes")
    ap.add_argument("--servo-supply", type=float, default=4.8,
                    help="HS-422 supply voltage, 4.8..6.0 V (speed 0.21..0.16 s/60 deg)")
    ap.add_argument("--servo-tau", type=float, default=SERVO_TAU_S,
                    help=f"servo first-order lag, s (default {SERVO_TAU_S})")
    ap.add_argument("--target", help="YAW_E,ELEVATION (degrees): report the true pointing error")
    ap.add_argument("--truth-log", help="file for the true-error series (actual joints, true "
                    "base, pointing, error every 10 ms)")
    ap.add_argument("--bootloader", action="store_true",
                    help="start in Debian's optiboot, as a real UNO: opening the port resets "
                         "into the bootloader, so `make upload PORT=<port>` flashes it")
    ap.add_argument("--flash-empty", action="store_true",
                    help="with --bootloader: the application flash starts erased")
    ap.add_argument("--magnetometer", choices=("hmc5883l", "qmc5883l"), default="hmc5883l",
                    help="the GY-87's magnetometer: the thesis's HMC5883L or a clone's QMC5883L")
    a = ap.parse_args(argv)
    if a.flash_empty and not a.bootloader:
        ap.error("--flash-empty needs --bootloader")
    target = None
    if a.target is not None:
        try:
            target = [math.radians(float(v)) for v in a.target.split(",")]
            if len(target) != 2:
                raise ValueError
        except ValueError:
            ap.error(f"--target wants YAW_E,ELEVATION in degrees, got {a.target!r}")
    try:
        att = [math.radians(float(v)) for v in a.attitude.split(",")]
        if len(att) != 3:
            raise ValueError
    except ValueError:
        ap.error(f"--attitude wants ROLL,PITCH,YAW in degrees, got {a.attitude!r}")

    def show(ev: str) -> None:
        if not (a.quiet and ev.startswith("servo")):
            print("event", ev, flush=True)

    try:
        build(quiet=True)
        tw = Twin(a.firmware, attitude=att, scenario=a.scenario, seed=a.seed,
                  realtime=not a.fast, servo_log=a.servo_log, link=a.link, faults=a.fault,
                  on_event=show, servo_supply=a.servo_supply, servo_tau=a.servo_tau,
                  target=target, truth_log=a.truth_log, bootloader=a.bootloader,
                  flash_empty=a.flash_empty, sensor_model=a.sensor_model,
                  calibrated=a.calibrated, magnetometer=a.magnetometer)
    except (TwinError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    with tw:
        print(f"serial port: {tw.port}" + (f" (also {a.link})" if a.link else ""), flush=True)
        if a.servo_log:
            print(f"servo log: {a.servo_log}", flush=True)
        if a.bootloader:
            print(f"optiboot in flash ({'application erased' if a.flash_empty else 'application kept'}"
                  f"): flash it with `make upload PORT={tw.port}`", flush=True)
        print("9600 baud 8N1; opening the port resets the MCU. Commands: set R P Y | fault NAME "
              "on|off | servo | truth | target YAW ELEV | profile | stats | quit", flush=True)
        t_end = time.monotonic() + a.duration if a.duration else None
        try:
            if t_end is not None:
                while tw.alive and time.monotonic() < t_end:
                    time.sleep(0.1)
            else:
                for line in sys.stdin:
                    line = line.strip()
                    if not line:
                        continue
                    if line in ("quit", "exit"):
                        break
                    try:
                        print(tw.command(line)["_reply"], flush=True)
                    except TwinError as exc:
                        print(f"error: {exc}", flush=True)
        except KeyboardInterrupt:
            pass
        if target is not None and tw.alive:
            tr = tw.truth_series()
            err = np.degrees(tr.error[np.isfinite(tr.error)])
            if len(err):
                print(f"true pointing error (actual joints on the true base vs target): "
                      f"mean {err.mean():.2f} deg, max {err.max():.2f} deg, last {err[-1]:.2f} "
                      f"deg over {tr.t[-1] - tr.t[0]:.1f} s", flush=True)
            else:
                print("true pointing error: no samples (the MCU runs once a client has opened "
                      "the serial port)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
