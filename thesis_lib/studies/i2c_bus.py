"""The firmware's own I2C traffic, captured on the emulated prototype (Figure 19).

:func:`capture_bus` boots the real firmware on the emulated prototype (lockstep, so the
capture is the same on every machine) with the harness's bus trace on, performs the thesis's
handshake (which makes the firmware initialise the GY-87), lets the 50 Hz loop run, and
decodes the trace with :mod:`thesis_lib.devices.i2c`. Optionally it also records the firmware's
raw-count stream (``S``): the counts it reports over serial are the bytes decoded on the bus.
"""
from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from thesis_lib.devices import i2c

__all__ = ["BusCapture", "capture_bus"]


@dataclass
class BusCapture:
    """A decoded capture of the emulated GY-87 bus."""

    messages: list[i2c.BusMessage]
    transactions: list[i2c.Transaction]
    accesses: list[i2c.RegisterAccess]
    attitude: tuple[float, float, float]
    """Base (roll, pitch, yaw) of the emulation, rad."""
    rows: list[dict] = field(default_factory=list)
    """Stream rows of the firmware (``t_us`` and the nine counts), if recorded."""

    @property
    def setup(self) -> list[i2c.RegisterAccess]:
        """The accesses before the loop's first data read (identification and configuration)."""
        for k, a in enumerate(self.accesses):
            if a.kind == "read" and a.names and a.names[0] == "ACCEL_XOUT_H":
                return self.accesses[:k]
        return list(self.accesses)

    @property
    def loop(self) -> list[i2c.RegisterAccess]:
        """The data reads of the loop (MPU6050 14 bytes, HMC5883L 6 bytes per iteration)."""
        return self.accesses[len(self.setup):]

    def transaction_of(self, access: i2c.RegisterAccess) -> i2c.Transaction:
        """The bus transaction behind a register access."""
        for tx in self.transactions:
            if tx.t_start == access.t:
                return tx
        raise KeyError(access)


def capture_bus(seconds: float = 0.06, *, attitude: Sequence[float] = (0.2, -0.1, 0.5),
                stream_s: float = 0.0, seed: int = 1) -> BusCapture:
    """Capture and decode the firmware's I2C traffic on the emulated prototype.

    Parameters
    ----------
    seconds : float
        Emulated seconds of main loop to capture after the handshake.
    attitude : (roll, pitch, yaw)
        Base attitude of the emulated GY-87, rad.
    stream_s : float
        If > 0, also record this many seconds of the firmware's 10 rows/s raw-count stream.
    seed : int
        Noise seed of the emulated sensors.
    """
    from thesis_lib.devices.prototype import Prototype, wait_device

    with tempfile.TemporaryDirectory(prefix="i2c_") as tmp:
        log = Path(tmp) / "i2c.log"
        rows: list[dict] = []
        with Prototype.open(port="emulated", lockstep=True, i2c_log=log, seed=seed,
                            attitude=tuple(float(v) for v in attitude)) as p:
            wait_device(p, seconds)
            if stream_s > 0:
                rec = p.record(stream_s, hz=10)
                rows = [{"t_us": int(t), **dict(zip(("ax", "ay", "az"), map(int, a))),
                         **dict(zip(("gx", "gy", "gz"), map(int, g))),
                         **dict(zip(("mx", "my", "mz"), map(int, m)))}
                        for t, a, g, m in zip(rec.t_us, rec.acc, rec.gyr, rec.mag)]
        msgs = i2c.read_trace(log)
    txs = i2c.decode(msgs)
    return BusCapture(msgs, txs, i2c.register_accesses(txs),
                      tuple(float(v) for v in attitude), rows)
