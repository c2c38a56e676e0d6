"""The emulated prototype's harness process: the firmware's real ELF on simavr with an emulated GY-87 (§4.3).

The harness ``firmware/twin/build/twin`` (C, libsimavr) runs the firmware's ``.elf`` on an
emulated ATmega328P at 16 MHz, answers its I2C bus as an MPU6050 + HMC5883L whose counts are
the inverse of the thesis sketch's conditioning (Appendix C, Eq 5.1), bridges its UART to a
pseudo-terminal (opening the port resets the MCU, as a UNO's DTR does) and decodes the three
servo pulse trains (PB1/PB2/PB3 = D9/D10/D11) into joint angles. This module starts it,
talks to its control channel and stops it.

Usage::

    from thesis_lib.devices.twin import Twin
    with Twin(attitude=(0.1, 0.0, 0.5), servo_log="servo.log") as tw:
        print(tw.port)                  # /dev/pts/N: any serial program can open it
        tw.set_attitude(0.2, 0.0, 0.0)  # radians (roll, pitch, yaw)
        ...

or from a shell (the classroom mode, real time)::

    python -m thesis_lib.twin --servo-log servo.log
    # prints "serial port: /dev/pts/N"; type `set 10 0 20` to tilt the base (degrees)

Sensor model (all in the harness, seeded, a function of emulated time only): specific force
``R^T [0, 0, 1] g``, body rates from the ZYX Euler rates, a field of unit magnitude in the
sketch's conditioned units with inclination −36° (Juiz de Fora, approximate), Gaussian noise
(defaults 60, 12.0, 3 counts for accelerometer, gyroscope, magnetometer) drawn from a counter-based
generator indexed by the 1 kHz sample number, and a constant seeded gyro bias (up to 180 counts,
1.4 °/s). The gyro counts what a real MPU6050 counts, the datasheet's 131 LSB per °/s at ±250 °/s
(7505.7 per rad/s, :data:`thesis_lib.core.hardware.GYRO_COUNTS_PER_RAD_S`), and the firmware
conditions with it, *not* with the sketch's ``G/2500`` (the thesis's erratum, 3.0× the true
rate), so the firmware's own equations return the emulated attitude as on a real board. These are counts at the thesis's ±2 g / ±250 °/s; the
emulated MPU6050 reads them out at the range the firmware configures (±8 g, ±2000 °/s: ÷4,
÷8, the gyro saturating beyond 2000 °/s; :func:`thesis_lib.core.hardware.mpu_words`), and the
firmware multiplies its words back before the conditioning.

Servo dynamics and the true pointing error: each servo is an HS-422 model
(``firmware/twin/servo_model.h``) that follows its pulses with the datasheet's speed for the
supply voltage (0.21 s/60° at 4.8 V, 0.16 s/60° at 6 V), an 8 µs deadband and a first-order
lag (``servo_tau``, default 0.03 s, an assumption), so the harness knows the *actual* joint
angles. Given a target (:meth:`Twin.set_target`, Table 6 convention: yaw_e about z up,
elevation above the horizon) it reports the angle between the arm's actual pointing (forward
kinematics of the actual joints on the *true* base attitude) and the target:
:meth:`Twin.truth` now, :meth:`Twin.truth_series` over the run.

The real bootloader (``bootloader=True``, ``firmware/twin/boot.h``): Debian's optiboot at
0x7E00 and the application below it kept or erased (``flash_empty``); opening the port resets
into optiboot (EXTRF, as a UNO's DTR), which answers avrdude's STK500 for about a second, so
``make upload PORT=<tw.port>`` flashes the emulated board as a real one
(:mod:`thesis_lib.devices.upload`). :meth:`Twin.stack` is the stack's high-water mark (the
lowest SP since the application started).

Caveats of simavr 1.6 (state them with any timing): an I2C bit is timed as 1 µs (about 10× a
100 kHz bus), a UART byte as 11 bit times (1.14 ms at 9600 baud, a real UART sends 10: 1.04 ms),
and simavr reports an address ACK as status 0x28 (the firmware's TWI master accepts it).

The wire protocol of the firmware itself is :mod:`thesis_lib.devices.protocol`, its driver
:mod:`thesis_lib.devices.prototype`; the logs are read by :mod:`thesis_lib.devices.twin.logs`.

Firmware: `firmware/twin/twin.c`, `gy87.c`, `servo_model.c`, `boot.c`, `phase.h`
"""
from __future__ import annotations

import collections
import math
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
import warnings
import weakref
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from thesis_lib.core.hardware import (SERVO_DEADBAND_US, SERVO_MAX_US, SERVO_MIN_US, SERVO_TAU_S,
                                      hs422_speed_dps, joint_from_width)
from thesis_lib.data.conditioning import THESIS_BOARD, BoardCalibration
from thesis_lib.devices.calibrate import RECORD_ADDR, encode_record

from thesis_lib.paths import FIRMWARE, ROOT

from thesis_lib.devices.twin.logs import Profile, ServoEvent, TruthLog, read_truth_log

__all__ = ["TWIN_BIN", "DEFAULT_ELF", "OPTIBOOT_HEX", "RAM_START", "STACK_MIN_FREE", "PHASES",
           "BYTE_S_SIM", "BYTE_S_REAL", "F_CPU", "TwinError", "Twin", "build", "find_firmware",
           "static_data_end", "joint_from_width", "hs422_speed_dps", "SERVO_MIN_US", "SERVO_MAX_US",
           "SERVO_TAU_S", "SERVO_DEADBAND_US", "MAGNETOMETERS", "SENSOR_PROFILES",
           "check_gyrocompass"]

TWIN_BIN: Path = FIRMWARE / "twin" / "build" / "twin"
"""The harness binary built by ``make -C firmware/twin``."""
DEFAULT_ELF: Path = FIRMWARE / "build" / "basecomp.elf"
"""The firmware built by ``make -C firmware`` (``firmware/PROTOCOL.md``)."""
OPTIBOOT_HEX: Path = Path("/usr/share/arduino/hardware/arduino/avr/bootloaders/optiboot/"
                          "optiboot_atmega328.hex")
"""Debian's optiboot for the ATmega328P (package arduino-core-avr): the UNO's bootloader."""
RAM_START = 0x100
"""First SRAM address of the ATmega328P (data space; the stack grows down from 0x8FF)."""
STACK_MIN_FREE = 256
"""Bytes that must stay free between the static data and the stack's lowest point."""
PHASES: dict[int, str] = {8: "setup", 1: "sensors", 2: "attitude", 3: "filters", 4: "serial",
                          5: "ik", 0: "idle", 6: "onboard", 7: "onboard_angles"}
"""GPIOR0 phase markers of the firmware (``firmware/PROTOCOL.md``)."""
F_CPU = 16_000_000


BYTE_S_SIM = 11 / (16e6 / 104 / 16)
"""Seconds per UART byte in simavr 1.6 (11 bit times at UBRR = 103: 1.144 ms)."""
BYTE_S_REAL = 10 / 9600
"""Seconds per byte of a real 8N1 UART at 9600 baud (1.042 ms)."""


def check_gyrocompass(hz: float, noise_deg: float, bias_deg: float) -> None:
    """The settings of an emulated gyrocompass feed (:meth:`Twin.gyrocompass`, the browser
    widget's): ``0 < hz <= 50`` sentences per second, finite ``noise_deg >= 0``, finite
    ``bias_deg``; a ``ValueError`` naming them otherwise."""
    if not (0 < hz <= 50 and math.isfinite(noise_deg) and noise_deg >= 0
            and math.isfinite(bias_deg)):
        raise ValueError(f"gyrocompass: need 0 < hz <= 50, noise_deg >= 0 and a finite "
                         f"bias_deg, got {hz!r}, {noise_deg!r}, {bias_deg!r}")


class TwinError(RuntimeError):
    """The harness failed to start, refused a command, or died."""


def build(quiet: bool = True) -> None:
    """Build the firmware and the harness (``make -s -C firmware`` and ``firmware/twin``).

    Raises
    ------
    TwinError
        With make's output when a build fails.
    """
    for d in (FIRMWARE, FIRMWARE / "twin"):
        r = subprocess.run(["make", "-s", "-C", str(d)], capture_output=True, text=True)
        if r.returncode != 0:
            raise TwinError(f"`make -s -C {d.relative_to(ROOT)}` failed:\n{r.stdout}{r.stderr}")
        if not quiet and r.stdout.strip():
            print(r.stdout.strip())


def static_data_end(elf: str | os.PathLike) -> int:
    """First SRAM address after the static data (.data + .bss) of an AVR ELF: its
    ``__bss_end`` symbol (avr-libc's linker script; ``_end`` is the same address), from its
    symbol table (``avr-nm``)."""
    r = subprocess.run(["avr-nm", str(elf)], capture_output=True, text=True)
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] in ("__bss_end", "_end"):
            return int(parts[0], 16) & 0xFFFF
    raise TwinError(f"no __bss_end symbol in {elf} (avr-nm: {r.stderr.strip() or 'absent'})")


def find_firmware(elf: str | os.PathLike | None = None) -> Path:
    """The firmware ELF to run: ``elf`` if given, else ``firmware/build/basecomp.elf``."""
    p = Path(elf) if elf is not None else DEFAULT_ELF
    if not p.exists():
        raise TwinError(f"firmware {p} not found; build it with `make -C firmware` "
                        "(or pass elf=...)")
    try:
        with open(p, "rb") as fh:
            head = fh.read(20)
    except OSError as exc:
        raise TwinError(f"firmware {p} cannot be read: {exc}") from None
    # an ELF (magic), 32-bit little-endian, e_machine 83 = EM_AVR (what simavr can run)
    if len(head) < 20 or head[:4] != b"\x7fELF":
        raise TwinError(f"firmware {p} is not an ELF file (starts {head[:8]!r}); the emulated "
                        "prototype runs the AVR ELF that `make -C firmware` builds, not a HEX")
    if head[4] != 1 or head[5] != 1 or int.from_bytes(head[18:20], "little") != 83:
        raise TwinError(f"firmware {p} is an ELF for another machine (e_machine "
                        f"{int.from_bytes(head[18:20], 'little')}, not 83 = AVR)")
    return p


def _kv(text: str) -> dict[str, str]:
    """``"ok time t=1.5 cycle=3"`` → ``{"t": "1.5", "cycle": "3"}``."""
    out = {}
    for tok in text.split():
        if "=" in tok:
            k, v = tok.split("=", 1)
            out[k] = v
    return out


def _fmt(x: float) -> str:
    return f"{x:.6f}"


def _sweep_stale_folders() -> list[Path]:
    """Remove ``twin_*`` temporary folders whose owning Python process is gone (killed before
    its finalizer could run, e.g. SIGKILL of a notebook kernel); returns those removed. A
    folder is recognised by its ``owner.pid`` file (written by :class:`Twin`); others are left
    alone."""
    removed = []
    for d in Path(tempfile.gettempdir()).glob("twin_*"):
        try:
            pid = int((d / "owner.pid").read_text().split()[0])
        except (OSError, ValueError, IndexError):
            continue
        if pid == os.getpid():
            continue
        try:
            os.kill(pid, 0)
            continue                                   # still running: its folder
        except ProcessLookupError:
            pass
        except PermissionError:
            continue                                   # someone else's live process
        shutil.rmtree(d, ignore_errors=True)
        removed.append(d)
    return removed


class _Resources:
    """What a :class:`Twin` must release (harness process, its reader thread, the stderr file,
    the temporary folder), kept apart from the Twin so that its finalizer does not keep the
    Twin alive (:func:`weakref.finalize`)."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.proc: subprocess.Popen | None = None
        self.reader: threading.Thread | None = None
        self.stderr = None
        self.timeout = 5.0


def _release(res: _Resources) -> None:
    """Stop the harness (``quit``, then SIGTERM, then SIGKILL), close its pipes, remove the
    temporary folder. Runs once: from :meth:`Twin.close`, when the Twin is collected, or at
    interpreter exit (before daemon threads are frozen). Writes go straight to the file
    descriptor, and a pipe whose reader thread is still inside a read is left to the OS, so
    that no buffered-I/O lock is ever waited for at shutdown."""
    p, timeout = res.proc, res.timeout
    if p is not None:
        if p.poll() is None:
            try:
                os.write(p.stdin.fileno(), b"quit\n")
            except (OSError, ValueError):
                pass
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.terminate()
                try:
                    p.wait(timeout)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        if res.reader is not None:            # the process has exited: its stdout ends
            res.reader.join(timeout)
        for f in (p.stdin, p.stdout if res.reader is None or not res.reader.is_alive() else None,
                  res.stderr):
            try:
                if f is not None:
                    f.close()
            except (OSError, ValueError):
                pass
    shutil.rmtree(res.tmp, ignore_errors=True)


MAGNETOMETERS = ("hmc5883l", "qmc5883l")
"""The magnetometers an emulated GY-87 can carry (``Twin(magnetometer=...)``)."""

SENSOR_PROFILES: dict[str, dict[str, tuple[float, ...]]] = {
    "thesis": {},
    "ideal": {"acc_offset": (0.0, 0.0, 0.0), "acc_gain": (16384.0, 16384.0, 16384.0),
              "mag_offset": (0.0, 0.0, 0.0), "mag_gain": (350.0, 350.0, 350.0)},
    "clone": {"acc_offset": (-310.0, 455.0, 620.0), "acc_gain": (16300.0, 16520.0, 16450.0),
              "mag_offset": (140.0, -260.0, 415.0), "mag_gain": (318.0, 402.0, 335.0),
              "mag_soft": (1.0, 0.06, -0.04, 0.06, 0.95, 0.03, -0.04, 0.03, 1.04)},
}
"""Sensor models of the emulated GY-87 (``Twin(sensors=...)``; counts = gain · value + offset
per axis, the body field first multiplied by ``mag_soft``). ``thesis``: the inverse of the
sketch's conditioning (so the thesis's constants are right for it; the default). ``ideal``: the
MPU6050's datasheet sensitivity (16 384 LSB/g), no offsets, an isotropic magnetometer (350
counts per field unit, about 0.26 G at gain 1370). ``clone``: made-up values of another board
(other offsets, a strong hard iron, unequal gains and a symmetric soft iron) — synthetic, for
exercising the calibration. The gyro counts the datasheet's 7505.7 per rad/s in all of them
(not the sketch's 2500: ``thesis_lib.data.conditioning.sketch_gyro_scale_error``)."""


class Twin:
    """A running emulated prototype (the harness process and its serial pty).

    Parameters
    ----------
    elf : path, optional
        Firmware ELF (default ``firmware/build/basecomp.elf``).
    attitude : (roll, pitch, yaw)
        Initial base attitude, rad.
    scenario : path or (t, roll, pitch, yaw[, specific_force, body_rate]) arrays, optional
        Base trajectory played from the MCU reset (s, rad; with six degrees of freedom also
        the specific force, m/s², and the body rates, rad/s, the sensors feel).
    counts : path or Recording, optional
        Raw counts replayed instead of the model (``t ax ay az gx gy gz mx my mz`` rows or a
        :class:`thesis_lib.data.recordings.Recording`).
    seed : int
        Noise seed (the run is a function of the seed and of emulated time only).
    noise : (acc, gyro, mag), optional
        Noise sigma in counts.
    gyro_bias : (x, y, z), optional
        Gyro bias in counts (default drawn from the seed).
    realtime : bool
        Throttle emulated time to wall time (the classroom); else run free (~3–5× real time
        measured here, see benchmarks/bench_twin.py).
    lockstep : bool
        Advance only in :meth:`run` (fully deterministic, serial included).
    lockstep_wait_s : float
        Wall seconds a lockstep :meth:`run` waits for the host's announced bytes before it is
        refused (never run on a partial input).
    servo_log, marker_log, uart_log : path, optional
        Files for the decoded pulses, every GPIOR0 marker, every UART byte.
    i2c_log : path, optional
        File for every I2C bus message (``firmware/twin/i2c_trace.h``; decoded by
        :func:`thesis_lib.devices.i2c.read_trace`).
    faults : iterable of str
        Faults active from the start (see :meth:`fault`).
    boot_ms : float
        Wall time the MCU stays in reset after a client opens the port.
    reset_on_open : bool
        Reset the MCU when a client opens the port (a UNO's DTR).
    link : path, optional
        Symlink to the pty (e.g. ``/tmp/ttyTWIN``) for programs that want a fixed name.
    build_first : bool
        Run :func:`build` when the harness binary is missing.
    servo_supply : float
        HS-422 supply voltage, 4.8–6.0 V: the servo models' speed (:func:`hs422_speed_dps`).
    servo_tau : float
        First-order lag of each servo model, s (:data:`SERVO_TAU_S`, an assumption).
    servo_deadband_us : float
        Deadband width, µs (:data:`SERVO_DEADBAND_US`, the datasheet's).
    target : (yaw_e, elevation), optional
        Pointing target of the true error from the start (rad; see :meth:`set_target`).
    truth_log : path, optional
        File for the truth series (default: a file in the twin's temporary directory);
        :meth:`truth_series` reads it.
    truth_dt : float
        Emulated seconds between truth-log rows.
    bootloader : bool or path
        Start in a bootloader (``True``: :data:`OPTIBOOT_HEX`), as a real UNO: opening the
        port resets into it for about a second (``make upload PORT=<tw.port>`` flashes the
        board there; ``firmware/twin/boot.h``), then the application runs.
    flash_empty : bool
        With ``bootloader``: the application flash starts erased (the ELF still gives the
        symbols; fast idle turns on only while the flash holds exactly that ELF's image).
    sensor_model : {"thesis", "datasheet"}
        ``"thesis"`` (default): white noise of ``noise`` counts and a seeded constant gyro bias.
        ``"datasheet"``: the MPU6050's noise densities (gyro 0.005 °/s/√Hz, accelerometer
        400 µg/√Hz over the DLPF bandwidth), a gyro bias random walk, seeded accelerometer
        zero-g offsets within the datasheet's tolerance, the HMC5883L's 2 mG noise and a steel
        hull's seeded hard and soft iron (``firmware/twin/gy87.c``, ``datasheet_sensor``).
    calibrated : bool
        With ``"datasheet"``: no accelerometer offsets and no hull iron (what a calibration
        removes); the noise and the bias walk stay.
    magnetometer : {"hmc5883l", "qmc5883l"}
        The board's magnetometer: the thesis's HMC5883L (0x1E) or the QMC5883L (0x0D) that
        most GY-87 clones carry (same field model, same faults; ``firmware/twin/gy87.c``).
    sensors : str or dict
        The emulated sensors' offsets and gains: a name of :data:`SENSOR_PROFILES`
        (``"thesis"``, ``"ideal"``, ``"clone"``) or a dict with any of ``acc_offset``,
        ``acc_gain``, ``mag_offset``, ``mag_gain`` (3 numbers each, counts and counts per unit)
        and ``mag_soft`` (9 numbers, row-major).
    calibration : "auto", "thesis", None or BoardCalibration
        The calibration record in the board's EEPROM at power-on (``firmware/PROTOCOL.md``
        "Calibration"): ``"thesis"`` the thesis's values (the emulated thesis board counts as
        calibrated with them), ``None`` a blank EEPROM (flag ``CAL_DEFAULT``), or a
        :class:`thesis_lib.data.conditioning.BoardCalibration`. ``"auto"`` (default):
        ``"thesis"`` with the thesis's sensors, ``None`` with others (an uncalibrated board).
    fast_idle : bool
        Skip the firmware's idle busy-wait (``firmware/twin/fastidle.h``: the harness jumps over
        whole rounds of the idle poll; ~3.5× faster and cycle-exact: the same lockstep session
        gives byte-identical serial, servo and marker logs, ``tests/test_twin_speed.py``).
        ``False`` emulates every idle instruction. When the
        ELF lacks the symbols it needs, the harness runs without it and :class:`Twin` warns
        (``RuntimeWarning``); :attr:`fast_idle_on` says whether it is on.
    """

    def __init__(self, elf=None, *, attitude: Sequence[float] = (0.0, 0.0, 0.0),
                 scenario=None, counts=None, seed: int = 1, noise=None, gyro_bias=None,
                 realtime: bool = False, lockstep: bool = False,
                 lockstep_wait_s: float = 60.0, servo_log=None,
                 marker_log=None, uart_log=None, i2c_log=None, faults: Iterable[str] = (),
                 boot_ms: float = 100.0, reset_on_open: bool = True, link=None,
                 build_first: bool = True, on_event: Callable[[str], None] | None = None,
                 start: bool = True, servo_supply: float = 4.8,
                 servo_tau: float = SERVO_TAU_S, servo_deadband_us: float = SERVO_DEADBAND_US,
                 target: Sequence[float] | None = None, truth_log=None,
                 truth_dt: float = 0.01, fast_idle: bool = True, bootloader=False,
                 flash_empty: bool = False, sensor_model: str = "thesis",
                 calibrated: bool = False,
                 magnetometer: str = "hmc5883l", sensors: str | dict = "thesis",
                 calibration="auto"):
        if build_first and not TWIN_BIN.exists():
            build()
        if not TWIN_BIN.exists():
            raise TwinError(f"harness {TWIN_BIN} not built; run `make -C firmware/twin`")
        self.elf = find_firmware(elf)
        _sweep_stale_folders()
        self._tmp = Path(tempfile.mkdtemp(prefix="twin_"))
        (self._tmp / "owner.pid").write_text(f"{os.getpid()}\n")
        self._res = _Resources(self._tmp)
        # the harness and the folder go with the Twin: on close(), on collection, at exit
        self._finalizer = weakref.finalize(self, _release, self._res)
        self.stderr_path = self._tmp / "harness.stderr"
        a = [float(v) for v in attitude]
        if len(a) != 3 or not all(math.isfinite(v) for v in a):
            self._finalizer()
            raise ValueError(f"Twin: attitude must be three finite angles (roll, pitch, yaw; rad), "
                             f"got {tuple(attitude)!r}")
        for opt, vals in (("noise", noise), ("gyro_bias", gyro_bias), ("target", target)):
            if vals is None:
                continue
            v = np.asarray(vals, dtype=float).reshape(-1)
            if v.size != (2 if opt == "target" else 3) or not np.all(np.isfinite(v)):
                self._finalizer()
                raise ValueError(f"Twin: {opt} must be {2 if opt == 'target' else 3} finite "
                                 f"numbers, got {vals!r}")
        args = [str(TWIN_BIN), "--attitude", ",".join(f"{math.degrees(v):.6f}" for v in a),
                "--seed", str(int(seed)), "--boot-ms", f"{boot_ms:g}"]
        if scenario is not None:
            args += ["--scenario", str(self._scenario_file(scenario))]
        if counts is not None:
            args += ["--counts", str(self._counts_file(counts))]
        if noise is not None:
            args += ["--noise", ",".join(f"{float(v):g}" for v in noise)]
        if sensor_model not in ("thesis", "datasheet"):
            raise ValueError(f"Twin: sensor_model must be 'thesis' or 'datasheet', got "
                             f"{sensor_model!r}")
        if sensor_model == "datasheet":
            if noise is not None:
                raise ValueError("Twin: noise= is for sensor_model='thesis' (the datasheet "
                                 "model has its own)")
            args += ["--sensor-model", "datasheet"] + (["--calibrated"] if calibrated else [])
        elif calibrated:
            raise ValueError("Twin: calibrated=True needs sensor_model='datasheet'")
        if gyro_bias is not None:
            args += ["--gyro-bias", ",".join(f"{float(v):g}" for v in gyro_bias)]
        if realtime:
            args.append("--realtime")
        if lockstep:
            args += ["--lockstep", "--lockstep-wait", f"{float(lockstep_wait_s):g}"]
        for opt, p in (("--servo-log", servo_log), ("--marker-log", marker_log),
                       ("--uart-log", uart_log), ("--i2c-log", i2c_log), ("--link", link)):
            if p is not None:
                args += [opt, str(p)]
        if magnetometer not in MAGNETOMETERS:
            raise ValueError(f"Twin: magnetometer must be one of {MAGNETOMETERS}, "
                             f"got {magnetometer!r}")
        self.magnetometer = magnetometer
        if magnetometer != "hmc5883l":
            args += ["--magnetometer", magnetometer]
        prof = SENSOR_PROFILES.get(sensors) if isinstance(sensors, str) else dict(sensors)
        if prof is None:
            raise ValueError(f"Twin: sensors must be one of {sorted(SENSOR_PROFILES)} or a dict, "
                             f"got {sensors!r}")
        for key, vals in prof.items():
            n = 9 if key == "mag_soft" else 3
            if key not in ("acc_offset", "acc_gain", "mag_offset", "mag_gain", "mag_soft"):
                raise ValueError(f"Twin: unknown sensors key {key!r}")
            v = [float(x) for x in vals]
            if len(v) != n or not all(math.isfinite(x) for x in v):
                raise ValueError(f"Twin: sensors[{key!r}] needs {n} finite numbers, got {vals!r}")
            args += ["--" + key.replace("_", "-"), ",".join(f"{x:.9g}" for x in v)]
        self.sensors = sensors
        if isinstance(calibration, str) and calibration == "auto":
            calibration = "thesis" if sensors == "thesis" else None
        if calibration is not None:
            if isinstance(calibration, str) and calibration == "thesis":
                calibration = THESIS_BOARD
            if not isinstance(calibration, BoardCalibration):
                raise ValueError(f"Twin: calibration must be 'auto', 'thesis', None or a "
                                 f"BoardCalibration, got {calibration!r}")
            args += ["--eeprom-init", f"{RECORD_ADDR:#x}:{encode_record(calibration).hex()}"]
        self.calibration = calibration
        faults = list(faults)
        if faults:
            args += ["--fault", ",".join(faults)]
        if not reset_on_open:
            args.append("--no-reset-on-open")
        self._fast_idle_wanted = bool(fast_idle)
        if not fast_idle:
            args.append("--no-fast-idle")
        if bootloader:
            hexfile = OPTIBOOT_HEX if bootloader is True else Path(bootloader)
            if not hexfile.exists():
                raise TwinError(f"bootloader {hexfile} not found (Debian package "
                                "arduino-core-avr: `make sysdeps`)")
            args += ["--bootloader", str(hexfile)]
            if flash_empty:
                args.append("--flash-empty")
        elif flash_empty:
            raise ValueError("Twin: flash_empty=True needs bootloader=True")
        self.bootloader = bool(bootloader)
        hs422_speed_dps(servo_supply)            # validates the voltage
        if not (servo_tau >= 0 and servo_deadband_us >= 0 and truth_dt > 0):
            raise ValueError(f"Twin: need servo_tau >= 0, servo_deadband_us >= 0, truth_dt > 0; "
                             f"got {servo_tau!r}, {servo_deadband_us!r}, {truth_dt!r}")
        self.truth_log = Path(truth_log) if truth_log is not None else self._tmp / "truth.log"
        args += ["--servo-supply", f"{servo_supply:g}", "--servo-tau", f"{servo_tau:g}",
                 "--servo-deadband", f"{servo_deadband_us:g}", "--truth-log",
                 str(self.truth_log), "--truth-dt", f"{truth_dt:g}"]
        if target is not None:
            ty, te = (math.degrees(float(v)) for v in target)
            args += ["--target", f"{ty:.6f},{te:.6f}"]
        self.servo_params = {"supply_v": float(servo_supply), "tau_s": float(servo_tau),
                             "deadband_us": float(servo_deadband_us),
                             "speed_dps": hs422_speed_dps(servo_supply)}
        args.append(str(self.elf))
        self.args = args
        self.servo_log = Path(servo_log) if servo_log is not None else None
        self.realtime, self.lockstep = realtime, lockstep
        self.port: str | None = None
        self.events: collections.deque[tuple[float, str]] = collections.deque(maxlen=100_000)
        """Every harness event ``(time.monotonic(), text)``, the most recent 100 000."""
        self.servo_events: collections.deque[ServoEvent] = collections.deque(maxlen=100_000)
        """Servo width changes (> 4 µs), the most recent 100 000."""
        self.resets: list[float] = []
        self._on_event = on_event
        self._replies: queue.Queue[str] = queue.Queue()
        self._lock = threading.Lock()
        self._cv = threading.Condition()
        self._proc: subprocess.Popen | None = None
        self._reader: threading.Thread | None = None
        self._closed = False
        if start:
            self.start()

    # ------------------------------------------------------------------ files
    def _scenario_file(self, scenario) -> Path:
        if isinstance(scenario, (str, os.PathLike)):
            return Path(scenario)
        scenario = list(scenario)
        if len(scenario) not in (4, 6):
            raise ValueError(f"scenario: expected (t, roll, pitch, yaw) or (t, roll, pitch, yaw, "
                             f"specific_force, body_rate), got {len(scenario)} items")
        t, r, p, y = (np.asarray(v, dtype=float).reshape(-1) for v in scenario[:4])
        for name, col in (("t", t), ("roll", r), ("pitch", p), ("yaw", y)):
            bad = np.flatnonzero(~np.isfinite(col))
            if col.shape != t.shape:
                raise ValueError(f"scenario: {name} has {col.size} rows, t has {t.size}")
            if bad.size:
                raise ValueError(f"scenario: {name} is not finite at row {bad[0]} "
                                 f"(t={t[bad[0]]!r}, {name}={col[bad[0]]!r}); "
                                 f"{bad.size} such row(s)")
        path = self._tmp / f"scenario_{len(os.listdir(self._tmp))}.txt"
        cols = [t, np.degrees(r), np.degrees(p), np.degrees(y)]
        header = "t_s roll_deg pitch_deg yaw_deg"
        if len(scenario) == 6:           # six degrees of freedom: what the sensors feel
            f, w = (np.asarray(v, dtype=float).reshape(-1, 3) for v in scenario[4:])
            if len(f) != len(t) or len(w) != len(t):
                raise ValueError(f"scenario: specific_force and body_rate need {len(t)} rows "
                                 f"(one per time), got {len(f)} and {len(w)}")
            for name, arr in (("specific_force", f), ("body_rate", w)):
                bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
                if bad.size:
                    raise ValueError(f"scenario: {name} is not finite at row {bad[0]} "
                                     f"(t={t[bad[0]]!r}); {bad.size} such row(s)")
            cols += [f, w]
            header += " fx_m_s2 fy_m_s2 fz_m_s2 wx_rad_s wy_rad_s wz_rad_s"
        rows = np.column_stack(cols)
        np.savetxt(path, rows, fmt="%.6f", header=header)
        return path

    def _counts_file(self, counts) -> Path:
        if isinstance(counts, (str, os.PathLike)):
            return Path(counts)
        rec = counts
        t = (rec.t_us - rec.t_us[0]) / 1e6
        rows = np.column_stack([t, rec.acc, rec.gyr, rec.mag])
        path = self._tmp / f"counts_{len(os.listdir(self._tmp))}.txt"
        np.savetxt(path, rows, fmt=["%.6f"] + ["%d"] * 9,
                   header="t_s ax ay az gx gy gz mx my mz (raw counts, replayed)")
        return path

    # ------------------------------------------------------------------ process
    def start(self) -> "Twin":
        """Start the harness; returns when it has printed its serial port."""
        if self._proc is not None:
            return self
        self._stderr = self._res.stderr = open(self.stderr_path, "w")
        self._proc = self._res.proc = subprocess.Popen(
            self.args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
            text=True, bufsize=1)
        self._reader = self._res.reader = threading.Thread(target=self._read_loop,
                                                           name="twin-reader", daemon=True)
        self._reader.start()
        deadline = time.monotonic() + self.WALL_TIMEOUT_S
        with self._cv:
            while self.port is None or not self._ready:
                left = deadline - time.monotonic()
                if left <= 0 or self._proc.poll() is not None:
                    break
                self._cv.wait(min(left, 0.1))
        if self.port is None or not self._ready:
            why = self._stderr_tail()           # before close() removes the file
            self.close()
            raise TwinError(f"harness did not start: {why}")
        if self._fast_idle_wanted and not self.fast_idle_on:
            why = self._stderr_tail()
            if "idle skip OFF" in why:              # the ELF lacks the skip's symbols
                warnings.warn(f"Twin: the idle skip is off, every idle instruction is emulated "
                              f"(several times slower): {why}", RuntimeWarning, stacklevel=2)
        return self

    _ready = False
    #: the harness skips the idle busy-wait (its "ready" line; firmware/twin/fastidle.h)
    fast_idle_on = False

    def _stderr_tail(self) -> str:
        try:
            return self.stderr_path.read_text()[-2000:].strip() or "(no output)"
        except OSError:
            return "(no stderr)"

    def _read_loop(self) -> None:
        assert self._proc is not None and self._proc.stdout is not None
        try:
            self._read_lines()
        except (ValueError, OSError):       # stdout closed under us (close() timed out)
            pass
        with self._cv:
            self._cv.notify_all()

    def _read_lines(self) -> None:
        for line in self._proc.stdout:
            line = line.rstrip("\n")
            if line.startswith("pty "):
                with self._cv:
                    self.port = line.split(" ", 1)[1]
                    self._cv.notify_all()
            elif line.startswith("ready"):
                with self._cv:
                    self.fast_idle_on = _kv(line).get("fast_idle") == "1"
                    self._ready = True
                    self._cv.notify_all()
            elif line.startswith("event "):
                now = time.monotonic()
                body = line[6:]
                kv = _kv(body)
                with self._cv:
                    self.events.append((now, body))
                    if body.startswith("servo"):
                        self.servo_events.append(ServoEvent(
                            float(kv["t"]), int(kv["ch"]), float(kv["us"]),
                            float(kv["joint_deg"]), now))
                    elif body.startswith("reset"):
                        self.resets.append(float(kv["t"]))
                    self._cv.notify_all()
                if self._on_event:
                    self._on_event(body)
            elif line.startswith(("ok", "err")):
                self._replies.put(line)

    @property
    def alive(self) -> bool:
        """The harness process is running."""
        return self._proc is not None and self._proc.poll() is None

    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._proc is not None else None

    WALL_TIMEOUT_S = 30.0
    """Default wall seconds to wait for the harness (start, a command's reply, a reset): it
    answers within milliseconds; the margin is for a heavily loaded machine."""

    def command(self, line: str, timeout: float | None = None) -> dict[str, str]:
        """Send one control command; return the reply's ``key=value`` fields.

        Raises
        ------
        TwinError
            On an ``err`` reply (its text), no reply within ``timeout``, or a dead harness.
        """
        if not self.alive:
            raise TwinError(f"harness is not running: {self._stderr_tail()}")
        timeout = self.WALL_TIMEOUT_S if timeout is None else timeout
        with self._lock:
            while not self._replies.empty():
                self._replies.get_nowait()
            try:
                self._proc.stdin.write(line.strip() + "\n")
                self._proc.stdin.flush()
            except (BrokenPipeError, OSError) as exc:
                raise TwinError(f"harness control channel closed ({exc})") from None
            try:
                reply = self._replies.get(timeout=timeout)
            except queue.Empty:
                raise TwinError(f"no reply to {line.strip()!r} within {timeout} s") from None
        if reply.startswith("err"):
            raise TwinError(f"harness refused {line.strip()!r}: {reply[4:]}")
        out = _kv(reply)
        out["_reply"] = reply
        return out

    # ------------------------------------------------------------------ base attitude
    def set_attitude(self, roll: float, pitch: float, yaw: float,
                     rates: Sequence[float] = (0.0, 0.0, 0.0)) -> float:
        """Set the base attitude now (rad), optionally ramping at ``rates`` (rad/s).

        Returns the emulated time (s) at which it took effect.
        """
        vals = [roll, pitch, yaw, *rates]
        if len(vals) != 6 or not all(math.isfinite(float(v)) for v in vals):
            raise ValueError(f"set_attitude: need finite roll, pitch, yaw and 3 rates, got {vals}")
        r = self.command("set " + " ".join(_fmt(math.degrees(float(v))) for v in vals))
        return float(r["t"])

    def play(self, t, roll, pitch, yaw, specific_force=None, body_rate=None) -> float:
        """Play a base trajectory (s, rad) from now; returns its emulated start time.

        With ``specific_force`` (N, 3) m/s² and ``body_rate`` (N, 3) rad/s (body frame, e.g.
        :meth:`thesis_lib.data.sea.ShipMotion.scenario6`) the emulated accelerometer and
        gyroscope read those instead of a body at rest on the interpolated attitude.
        """
        scn = (t, roll, pitch, yaw)
        if (specific_force is None) != (body_rate is None):
            raise ValueError("play: give both specific_force and body_rate, or neither")
        if specific_force is not None:
            scn = scn + (specific_force, body_rate)
        r = self.command(f"scenario {self._scenario_file(scn)}")
        return float(r["t"])

    def replay(self, counts) -> float:
        """Replay raw counts (a Recording or a counts file) from now."""
        r = self.command(f"counts {self._counts_file(counts)}")
        return float(r["t"])

    def attitude(self) -> tuple[float, float, float, float]:
        """``(t, roll, pitch, yaw)`` of the emulated base now (s, rad)."""
        r = self.command("attitude")
        return (float(r["t"]), math.radians(float(r["roll"])), math.radians(float(r["pitch"])),
                math.radians(float(r["yaw"])))

    def fault(self, name: str, on: bool = True) -> float:
        """Switch a fault: ``noack-mpu``, ``noack-hmc``, ``freeze-mpu``, ``freeze-hmc``,
        ``mag-overflow`` (also ``noack``, ``freeze`` for both chips; the magnetometer faults
        act on whichever chip is fitted), ``sda-stuck`` (the MPU6050 holds SDA low until a bus
        clear clocks it out: 5 SCL pulses, then the fault clears itself) and
        ``sda-stuck-hard`` (never freed). Returns its time."""
        r = self.command(f"fault {name} {'on' if on else 'off'}")
        return float(r["t"])

    def clear_faults(self) -> None:
        self.command("fault clear")

    # ------------------------------------------------------------------ observation
    def time(self) -> float:
        """Emulated time now, s since the harness started."""
        return float(self.command("time")["t"])

    def servo(self) -> dict[str, float]:
        """Decoded pulses of each servo: last width ``us1..3``, median of the last five
        ``med1..3`` (rejects the few-µs jitter of the firmware's pulse ISR), ``period1..3``
        (µs), ``pulses1..3``."""
        return {k: float(v) for k, v in self.command("servo").items() if k != "_reply"}

    def joints_deg(self) -> np.ndarray:
        """Joint angles (degrees) decoded from the median of each servo's last five pulses."""
        s = self.servo()
        return joint_from_width([s["med1"], s["med2"], s["med3"]])

    def gyrocompass(self, hz: float | None, noise_deg: float = 0.0,
                    bias_deg: float = 0.0) -> dict[str, float]:
        """(issue 19) A ship's gyrocompass on the serial line: ``$HEHDT,<deg>,T*hh`` of the
        true heading (``-yaw``, degrees clockwise from north) plus ``bias_deg`` and seeded
        white noise of ``noise_deg`` RMS, ``hz`` sentences per emulated second (``None`` or 0:
        off). A sentence waits while a host line is partly received. The firmware uses it
        with ``H1`` (PROTOCOL.md "Heading"). Returns the harness's counters (``sent``,
        ``deferred`` polls)."""
        if not hz:
            r = self.command("gyrocompass off")
        else:
            check_gyrocompass(hz, noise_deg, bias_deg)
            r = self.command(f"gyrocompass {hz:g} {noise_deg:g} {bias_deg:g}")
        return {k: float(v) for k, v in r.items() if k != "_reply"}

    # ------------------------------------------------------------------ truth (servo models)
    def set_target(self, yaw_e: float, elevation: float) -> float:
        """The pointing target of the true error (rad; Table 6 convention: yaw_e about z up from
        the reference heading, elevation above the horizon). Returns its emulated time."""
        if not (math.isfinite(yaw_e) and math.isfinite(elevation)
                and abs(elevation) <= math.pi / 2 + 1e-12):
            raise ValueError(f"set_target: need finite yaw_e and |elevation| <= pi/2 (rad), "
                             f"got {yaw_e!r}, {elevation!r}")
        r = self.command(f"target {math.degrees(yaw_e):.6f} {math.degrees(elevation):.6f}")
        return float(r["t"])

    def clear_target(self) -> None:
        self.command("target off")

    def truth(self) -> dict[str, float]:
        """Now: ``t``, commanded and actual joints ``cmd1..3``, ``act1..3``, the true base
        ``roll pitch yaw``, the actual pointing ``yaw_e elev`` and ``error`` (all rad; NaN
        where unknown)."""
        r = self.command("truth")
        out = {k: (float(v) if k == "t" else math.radians(float(v)))
               for k, v in r.items() if k not in ("_reply", "err_deg")}
        out["error"] = math.radians(float(r["err_deg"]))
        return out

    def truth_series(self) -> TruthLog:
        """The whole run so far from the truth log (one row per ``truth_dt`` of emulated time):
        commanded and actual joints, true base, actual pointing, true pointing error."""
        self.command("time")                  # the harness flushes the log every 0.1 s / run
        return read_truth_log(self.truth_log)

    def true_error(self) -> tuple[np.ndarray, np.ndarray]:
        """``(t, error)``: the true pointing error (rad) over the run so far."""
        tr = self.truth_series()
        return tr.t, tr.error

    def eeprom(self, addr: int, value: int | None = None) -> int:
        """Read (or write, then read) one byte of the MCU's EEPROM, which survives resets."""
        r = self.command(f"eeprom {int(addr)}" + ("" if value is None else f" {int(value)}"))
        return int(r["value"])

    def profile(self, reset: bool = False) -> Profile:
        """Cycles per GPIOR0 phase (names from :data:`PHASES`) and per loop iteration."""
        if reset:
            self.command("profile reset")
            return Profile(0, 0.0, 0, 0, {})
        r = self.command("profile")
        phases = {}
        for k, v in r.items():
            if k.startswith("phase"):
                n, tot, lo, hi = (int(x) for x in v.split(","))
                name = PHASES.get(int(k[5:]), f"marker{k[5:]}")
                phases[name] = {"n": n, "total": tot, "mean": tot / n, "min": lo, "max": hi}
        return Profile(int(r["loops"]), float(r["loop_mean"]), int(r["loop_min"]),
                       int(r["loop_max"]), phases)

    def stack(self, reset: bool = False) -> dict[str, int]:
        """Stack high-water mark since the application started (or since ``reset``):
        ``sp_min`` (the lowest SP, data address), ``used`` (bytes of stack below RAMEND at
        that point), ``free`` (bytes between the end of the ELF's static data, ``heap_start``
        = ``__bss_end``, and the lowest SP; the firmware does not allocate from the heap)."""
        if reset:
            self.command("stack reset")
            return {}
        r = self.command("stack")
        sp, ramend = int(r["sp_min"]), int(r["ramend"])
        heap = static_data_end(self.elf)
        if sp > ramend:
            raise TwinError("stack: the application has not run yet (no SP recorded)")
        return {"sp_min": sp, "ramend": ramend, "used": ramend - sp, "heap_start": heap,
                "free": sp + 1 - heap}

    def boot(self) -> dict[str, int]:
        """The bootloader's counters (``firmware/twin/boot.h``): ``active``, ``base``,
        ``dtr_resets``, ``wdt_fixes``, ``app_starts``, ``app_empty``, ``flash_is_elf``
        (the flash holds exactly the ELF's image), ``fast_idle``."""
        return {k: int(v) for k, v in self.command("boot").items() if k != "_reply"}

    def wait_app_start(self, after: int = 0, timeout: float = WALL_TIMEOUT_S) -> None:
        """(bootloader) Wait until the application has started more than ``after`` times."""
        self.wait_for(lambda: sum(1 for _, e in list(self.events) if e.startswith("appstart"))
                      > after, timeout, "the application to start")

    def stats(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.command("stats").items() if k != "_reply"}

    def run(self, seconds: float, host_bytes: int | None = None, timeout: float = 120.0,
            until_newline: bool = False) -> float:
        """(lockstep) Advance ``seconds`` of emulated time; returns the time reached.

        ``host_bytes``: the total number of bytes the host has written to the port so far;
        the harness waits until all have arrived before it runs, so they reach the MCU at
        the same cycle in every run. ``last_run`` keeps the reply (``tx``: bytes the harness
        has written to the port in all, for the host to wait for in turn; ``undelivered``:
        host bytes the harness could not keep, beyond its 4 MiB buffer — counted as arrived,
        so a run never waits for them, and reported so the caller can raise).
        ``until_newline``: end the run early, right after the MCU has sent a ``\\n`` (a reply
        line is then seen when it is complete, in one round trip instead of many short runs).
        """
        if not self.lockstep:
            raise TwinError("run() needs Twin(lockstep=True)")
        nb = int(host_bytes) if host_bytes is not None else (0 if until_newline else None)
        cmd = (f"run {seconds:.9f}" + (f" {nb}" if nb is not None else "")
               + (" nl" if until_newline else ""))
        self.last_run = self.command(cmd, timeout=timeout)
        return float(self.last_run["t"])

    last_run: dict[str, str] = {}

    def reset(self) -> None:
        """Reset the MCU now (as the reset button)."""
        n = len(self.resets)
        if not self.alive:
            raise TwinError("harness is not running")
        self._proc.stdin.write("reset\n")
        self._proc.stdin.flush()
        self.wait_for(lambda: len(self.resets) > n, self.WALL_TIMEOUT_S, "reset")

    def wait_for(self, predicate: Callable[[], bool], timeout: float, what: str = "event"):
        """Block until ``predicate()`` (checked on every harness event) or ``timeout``."""
        deadline = time.monotonic() + timeout
        with self._cv:
            while not predicate():
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TwinError(f"timed out after {timeout} s waiting for {what}")
                if not self.alive:
                    raise TwinError(f"harness died waiting for {what}: {self._stderr_tail()}")
                self._cv.wait(min(left, 0.1))

    def wait_servo(self, channel: int, after_t: float, timeout: float = 30.0,
                   predicate: Callable[[ServoEvent], bool] | None = None) -> ServoEvent:
        """First servo event on ``channel`` with emulated ``t > after_t`` (and ``predicate``)."""
        found: list[ServoEvent] = []

        def check():
            for ev in list(self.servo_events):
                if ev.channel == channel and ev.t > after_t and (predicate is None or predicate(ev)):
                    found.append(ev)
                    return True
            return False
        self.wait_for(check, timeout, f"servo {channel} change after t={after_t:.3f}")
        return found[0]

    # ------------------------------------------------------------------ shutdown
    def close(self, timeout: float = 5.0) -> None:
        """Stop the harness (``quit``, then SIGTERM, then SIGKILL) and remove temp files.
        Idempotent; also done when the Twin is collected and at interpreter exit."""
        if self._closed:
            return
        self._closed = True
        self._res.timeout = timeout
        self._finalizer()

    def __enter__(self) -> "Twin":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


