"""A BROAD trial replayed through the emulated prototype: the onboard estimator on the AVR.

The trial is converted to the GY-87 counts the firmware would have read (the firmware's
conditioning, :data:`thesis_lib.data.conditioning.FIRMWARE_COUNTS`, inverted, then clipped to the ranges the
firmware configures) and replayed, sample and hold at BROAD's 285.7 Hz, by the simavr harness
(``firmware/twin``) to the real ELF, whose 50 Hz loop reads it. With ``O1`` selected the host
polls ``F`` (the onboard estimate of that iteration's read, µs since the MCU reset, which is
also the replay clock) and the estimates are scored against BROAD's truth at the rows read. The
same counts, read at the same instants, go through the host build of the same C code
(:func:`thesis_lib.estimators.orientation.qfilter.run`) for the Python figure next to it.

Counts (firmware conditioning inverted, at the thesis's ranges, FS_SEL = AFS_SEL = 0):

* accelerometer: ``AX = 16400·ax + 200``, ``AY = 16500·ay + 200``, ``AZ = 16600·az − 800`` with
  ``a`` in g (BROAD's m/s² / 9.80665);
* gyroscope: ``G = 7505.7·ω``, what a real MPU6050 at ±250 °/s gives (the datasheet's
  131 LSB/(°/s) × 180/π, :data:`thesis_lib.core.hardware.GYRO_COUNTS_PER_RAD_S`), which the
  emulated chip emits and the firmware conditions with (not the sketch's ``G/2500``, the
  thesis's erratum: 3.0× the true rate);
* magnetometer: BROAD's field divided by its mean norm over the first second (the sketch's
  conditioning expects a unit field), then ``MX = 354·bx − 390``, ``MY = 365·by + 302``,
  ``MZ = 348·bz − 302``, clipped to the HMC5883L's 12-bit output range −2048…2047 at the gain
  the firmware configures (1370 LSB/Ga; beyond it the chip reports −4096, an overflow fault).

The harness's emulated MPU6050 turns them into the words of the full scale the firmware
configures (±8 g, ±2000 °/s, ``firmware/hardware.json`` "mpu6050"): count / 2^AFS_SEL (or
2^FS_SEL), int16, and the full-scale word beyond the datasheet's full scale
(:func:`thesis_lib.core.hardware.mpu_words`); the firmware multiplies the words back
(:func:`~thesis_lib.core.hardware.thesis_counts`) before its conditioning. The host build
below sees the same words. :func:`broad_counts` reports the fraction clipped at those ranges.

Ranges the motion needs (:func:`range_effect`, rows of ``benchmarks/bench_orientation.py``):
BROAD's fast rotation (07, up to 1446 °/s) needs the MPU6050's ±2000 °/s, its fast translation
(15, up to 5.5 g) ±8 g; at ±250 °/s and ±2 g the onboard filter is tens of degrees off on
trials 07, 15 and 24; the firmware configures ±2000 °/s and ±8 g (``firmware/hardware.json``).
They cost resolution only: on a real chip 16.4 LSB/(°/s) (0.061 °/s a count) and 4096 LSB/g
(0.24 mg), below the sensor's noise at the 50 Hz loop's single reads (0.005 °/s/√Hz and
400 µg/√Hz over the 260 Hz bandwidth: 0.08 °/s and 6 mg RMS; the densities are the same at
every range). The emulated gyro, at a real chip's 7505.7 counts per rad/s at ±250 °/s, has
the same 0.061 °/s word at ±2000 °/s.
"""
from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from thesis_lib.core import hardware
from thesis_lib.data import conditioning, datasets
from thesis_lib.sensors import attitude as sensors
from thesis_lib.estimators.orientation import metrics, qfilter, quat

__all__ = ["MAG_RANGE", "REAL_GYRO_LIMIT", "MPU6050_RANGES", "broad_counts", "ReplayResult",
           "replay", "write_counts", "range_effect"]

MAG_RANGE = (-2048, 2047)
"""HMC5883L output range (counts); the firmware treats −4096 as an overflow fault."""
REAL_GYRO_LIMIT = math.radians(hardware.FIRMWARE_GYRO_FULL_SCALE_DPS)
"""rad/s at which a real MPU6050 at the firmware's gyro setting (±2000 °/s) saturates."""
STANDARD_GRAVITY = hardware.STANDARD_GRAVITY
MPU6050_RANGES = {"gyro_dps": tuple(float(v) for v in hardware.MPU6050["gyro_full_scale_dps"]),
                  "acc_g": tuple(float(v) for v in hardware.MPU6050["acc_full_scale_g"])}
"""The MPU6050's full-scale settings (FS_SEL, AFS_SEL 0..3: ±250…±2000 °/s, ±2…±16 g), read from
:data:`thesis_lib.core.hardware.MPU6050` (the datasheet's tables in ``hardware.json``, with
their sensitivities); the noise densities are the same at every range."""


def range_effect(trial: str, gyro_dps: float, acc_g: float, decimate: int = 6) -> dict:
    """The onboard estimator (host build, default parameters) on a BROAD trial whose gyro and
    accelerometer are clipped per axis at ``±gyro_dps`` °/s and ``±acc_g`` g, as an MPU6050 at
    those full-scale settings would clip them: BROAD's errors, plus the fractions of samples
    clipped. Resolution is not modelled (one count is 0.061 °/s and 0.24 mg even at
    ±2000 °/s and ±8 g, below the sensor's noise at 50 Hz)."""
    from thesis_lib.studies import estimators as study

    data = study.trial_data(trial, decimate)
    lim_g, acc = math.radians(gyro_dps), data.acc / STANDARD_GRAVITY
    gyr = np.clip(data.gyr, -lim_g, lim_g)
    q = qfilter.run(gyr, np.clip(acc, -acc_g, acc_g), data.mag, 1.0 / data.rate_hz)
    out = metrics.broad_errors(q, data.trial, decimate=decimate)
    out["gyro_clipped"] = float(np.mean((np.abs(data.gyr) > lim_g).any(axis=1)))
    out["acc_clipped"] = float(np.mean((np.abs(acc) > acc_g).any(axis=1)))
    return out


def broad_counts(trial: datasets.BroadTrial | str) -> dict:
    """The trial as GY-87 counts (module docstring): ``{"t", "counts" (N, 9) int64 at the
    thesis's ranges,
    "clipped" (fraction of samples clipped per sensor), "over_real_gyro_range"}``."""
    tr = datasets.load_broad(trial) if isinstance(trial, str) else trial
    c = conditioning.FIRMWARE_COUNTS
    first = tr.t < tr.t[0] + 1.0
    field_norm = float(np.linalg.norm(tr.mag[first], axis=1).mean())
    vals = {"acc": tr.acc / STANDARD_GRAVITY, "gyr": tr.gyr, "mag": tr.mag / field_norm}
    counts, clipped = [], {}
    for sensor in ("acc", "gyr", "mag"):
        r = np.rint(sensors.counts_from_values(vals[sensor], c, sensor, quantise=False))
        if sensor == "mag":
            lo, hi = MAG_RANGE
            clipped[sensor] = float(np.mean(((r < lo) | (r > hi)).any(axis=1)))
            r = np.clip(r, lo, hi)
        counts.append(r.astype(np.int64))
    # the MPU6050's counts stay at the thesis's ranges (the emulated chip scales them); clipped:
    # the samples whose words are at full scale at the firmware's ranges
    acc_w, gyr_w = hardware.mpu_words(counts[0], counts[1])
    for sensor, w in (("acc", acc_w), ("gyr", gyr_w)):
        clipped[sensor] = float(np.mean(((w == 32767) | (w == -32768)).any(axis=1)))
    return {"t": tr.t - tr.t[0], "counts": np.hstack(counts), "clipped": clipped,
            "over_real_gyro_range": float(np.mean(np.abs(tr.gyr).max(axis=1) > REAL_GYRO_LIMIT)),
            "field_norm_uT": field_norm}


def write_counts(path: str | Path, t: np.ndarray, counts: np.ndarray) -> Path:
    """Write a harness counts file (``t ax ay az gx gy gz mx my mz`` rows)."""
    path = Path(path)
    np.savetxt(path, np.column_stack([t, counts]), fmt=["%.6f"] + ["%d"] * 9,
               header="t_s ax ay az gx gy gz mx my mz (BROAD as GY-87 counts, replayed)")
    return path


@dataclass
class ReplayResult:
    """Outcome of :func:`replay` (errors in degrees, BROAD's metric over the movement rows
    that the polled reads fall on)."""

    trial: str
    seconds: float
    t_read: np.ndarray                 # read instants of the polled estimates (s since reset)
    rows: np.ndarray                   # BROAD rows they read
    q_device: np.ndarray               # onboard estimate reported by F (ENU)
    q_python: np.ndarray               # host build on the same counts at the same reads
    device: dict = field(default_factory=dict)
    python: dict = field(default_factory=dict)
    device_vs_python_deg: float = float("nan")   # RMS angle between the two estimates
    python_shift_1ms_deg: float = float("nan")   # the host's own change with reads 1 ms later
    overruns: int = -1
    profile: dict = field(default_factory=dict)   # cycles per loop of each GPIOR0 phase
    clipped: dict = field(default_factory=dict)
    wall_s: float = 0.0


def _parse_f(line: str):
    parts = line.split()
    if len(parts) != 6 or parts[0] != "F":
        return None
    try:
        return int(parts[1]), float(parts[2]), float(parts[3]), float(parts[4]), int(parts[5])
    except ValueError:
        return None


def replay(trial: str = "02_undisturbed_slow_rotation_B", seconds: float | None = None, *,
           read_hz: float = 5.0, hmc_hz: float = 15.0, select: int = 1) -> ReplayResult:
    """Replay ``trial`` (its first ``seconds``, default all) through the emulated prototype
    with the onboard estimator selected (``O1``), polling ``F`` at ``read_hz``.

    Needs the firmware and the harness (``make firmware``). Takes about 0.3 s of wall time per
    emulated second here.
    """
    from thesis_lib.devices.twin import Twin

    t_wall = time.perf_counter()
    tr = datasets.load_broad(trial)
    bc = broad_counts(tr)
    t_rows, counts = bc["t"], bc["counts"]
    if seconds is not None:
        keep = t_rows <= seconds
        t_rows, counts = t_rows[keep], counts[keep]
    total = float(t_rows[-1])
    got = []
    with tempfile.TemporaryDirectory(prefix="broad_replay_") as tmp:
        path = write_counts(Path(tmp) / "counts.txt", t_rows, counts)
        with Twin(counts=path, lockstep=True) as tw:
            link = _Link(tw)
            link.step(b"", 0.2)                    # "a"
            link.step(b"a", 0.3)                   # banner
            lines = link.step(b"O%d\nFQ" % select, 0.1)
            f0 = next(p for p in map(_parse_f, lines) if p)
            # O1 is executed in the serial phase of the iteration whose read F reports: the
            # onboard estimator starts afresh in the next iteration
            first_read = f0[0] * 1e-6 + 0.02
            tw.profile(reset=True)
            dt_poll = 1.0 / read_hz
            t = f0[0] * 1e-6
            while t < total - dt_poll:
                got += [p for p in map(_parse_f, link.step(b"F", dt_poll)) if p]
                t += dt_poll
            prof = tw.profile()
            lines = link.step(b"Q", 0.1)
            overruns = int(next(ln for ln in lines if ln.startswith("Q ")).split()[4])
            reset_t = tw.resets[-1] if tw.resets else 0.0
            link.close()
    got = np.array(sorted({g[0]: g for g in got}.values()), dtype=float)
    t_read = got[:, 0] * 1e-6
    rpy = got[:, 1:4].copy()
    rpy[:, 2] += math.pi / 2               # NWU yaw (as R/F report it) -> ENU
    q_dev = quat.from_zyx(rpy[:, 0], rpy[:, 1], rpy[:, 2])

    # the same counts, read at the loop's instants, through the host build of the same code
    n_loop = int(round((t_read[-1] - first_read) / 0.02)) + 1
    t_loop = first_read + 0.02 * np.arange(n_loop)

    def host(shift: float):
        row_mpu = np.searchsorted(t_rows, t_loop + shift, side="right") - 1
        t_hmc = np.floor((t_loop + shift + reset_t) * hmc_hz) / hmc_hz - reset_t
        row_hmc = np.clip(np.searchsorted(t_rows, t_hmc, side="right") - 1, 0, None)
        # what the firmware conditions: the chip's words, multiplied back to thesis counts
        a_c, g_c = hardware.thesis_counts(*hardware.mpu_words(counts[row_mpu, 0:3],
                                                               counts[row_mpu, 3:6]))
        acc, gyr, _ = sensors.condition(a_c, g_c, np.ones((1, 3)), conditioning.FIRMWARE_COUNTS)
        mag = sensors.condition_mag(counts[row_hmc, 6:9], conditioning.FIRMWARE_COUNTS)
        return qfilter.run(gyr, acc, mag, 0.02), row_mpu

    q_loop, row_mpu = host(0.0)
    k = np.clip(np.rint((t_read - first_read) / 0.02).astype(int), 0, n_loop - 1)
    q_py = q_loop[k]
    rows = row_mpu[k]
    # how much the host result itself moves when every read is 1 ms later (the sensitivity
    # of the filter to which samples it reads, against which device vs host is to be judged)
    shifted = host(1e-3)[0][k]
    sens = np.degrees(quat.angle(quat.multiply(shifted, quat.conjugate(q_py))))
    truth = tr.quat[rows]
    mask = tr.movement[rows] & np.isfinite(truth).all(axis=1)

    def errs(q):
        if not mask.any():  # no movement row read (a replay shorter than the first rest)
            return {"total": math.nan, "heading": math.nan, "inclination": math.nan, "n": 0}
        e = metrics.error_angles(q, truth)
        return {name: metrics.rmse_deg(v, mask) for name, v in e.items()} | {"n": int(mask.sum())}

    diff = np.degrees(quat.angle(quat.multiply(q_dev, quat.conjugate(q_py))))
    per_loop = {name: v["total"] / max(v["n"], 1) for name, v in prof.phases.items()}
    return ReplayResult(trial=tr.name, seconds=total, t_read=t_read, rows=rows, q_device=q_dev,
                        q_python=q_py, device=errs(q_dev), python=errs(q_py),
                        device_vs_python_deg=float(np.sqrt(np.mean(diff ** 2))),
                        python_shift_1ms_deg=float(np.sqrt(np.mean(sens ** 2))),
                        overruns=overruns,
                        profile={"per_phase_mean": per_loop,
                                 "onboard_max": prof.phases.get("onboard", {}).get("max"),
                                 "loop_mean": prof.loop_mean},
                        clipped=bc["clipped"] | {"over_real_gyro_range": bc["over_real_gyro_range"]},
                        wall_s=time.perf_counter() - t_wall)


class _Link:
    """The host end of the emulated UNO's serial port in lockstep: send, advance, collect the
    complete lines the harness wrote (waits until every byte it reports sent has arrived)."""

    def __init__(self, tw) -> None:
        import serial

        self.tw = tw
        self.port = serial.Serial(tw.port, 9600, timeout=0)
        time.sleep(0.3)  # the harness holds the MCU in reset for boot_ms after the open
        self.sent = self.received = 0
        self.buf = b""

    def step(self, data: bytes, secs: float) -> list[str]:
        if data:
            self.port.write(data)
            self.port.flush()
            self.sent += len(data)
        self.tw.run(secs, host_bytes=self.sent)
        need = int(self.tw.last_run.get("tx", 0))
        deadline = time.monotonic() + 10.0
        while self.received < need and time.monotonic() < deadline:
            chunk = self.port.read(4096)
            if chunk:
                self.received += len(chunk)
                self.buf += chunk
            else:
                time.sleep(0.001)
        cut = self.buf.rfind(b"\n") + 1
        lines = self.buf[:cut].decode("latin-1").split("\r\n")[:-1] if cut else []
        self.buf = self.buf[cut:]
        return lines

    def close(self) -> None:
        self.port.close()
