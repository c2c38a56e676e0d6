"""Onboard pointing's deadband lead (issue 19, ``servo_lead`` in ``firmware/basecomp/servo_map``):
the firmware's C (through ``hostcheck lead``) against a servo with the HS-422's deadband as the
twin models it (``firmware/twin/servo_model.c``: no drive while the pulse is within half the
deadband of the position, else to that edge), written here from that rule."""
from __future__ import annotations

import subprocess

import numpy as np
import pytest

from thesis_lib.core import hardware

HALF = hardware.SERVO["deadband_us"] / 2          # 4 us: the servo law's one definition
LO, HI = hardware.SERVO["min_us"], hardware.SERVO["max_us"]


@pytest.fixture(scope="module")
def lead(hostcheck):
    def run(desired: np.ndarray) -> np.ndarray:
        data = "".join(f"{a} {b} {c}\n" for a, b, c in desired.astype(int))
        out = subprocess.run([str(hostcheck), "lead"], input=data.encode(), check=True,
                             capture_output=True, timeout=60).stdout.decode()
        return np.array([line.split() for line in out.splitlines()], dtype=int)
    return run


def _servo(pulses: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Positions (us) of deadband servos given each pulse long enough to settle."""
    pos, out = start.astype(float).copy(), []
    for c in pulses:
        e = c - pos
        pos = np.where(np.abs(e) > HALF, c - np.sign(e) * HALF, pos)
        out.append(pos.copy())
    return np.array(out)


def test_the_lead_puts_a_deadband_servo_on_the_desired_pulse(lead) -> None:
    rng = np.random.default_rng(19)
    # a ship's joints: slow swings plus steps of a few us, away from the end stops
    k = np.arange(400)
    desired = np.rint(1472 + np.outer(60 * np.sin(2 * np.pi * k / 150), [1.0, -0.7, 0.4])
                      + np.cumsum(rng.integers(-2, 3, (400, 3)), axis=0)).astype(int)
    got = lead(desired)
    sent, predicted = got[:, :3], got[:, 3:]
    led = _servo(sent, desired[0])
    plain = _servo(desired, desired[0])
    moving = np.abs(np.diff(desired, axis=0, prepend=desired[:1])) > 0
    assert np.array_equal(led, predicted)                 # the C predicts the servo it drives
    assert np.array_equal(led[moving], desired[moving])   # on the pulse whenever it moves
    assert np.mean(np.abs(plain - desired)[moving]) > 0.75 * HALF  # without: up to 4 us behind
    assert np.all(np.abs(sent - desired) <= HALF)


def test_the_lead_never_leaves_the_servo_range(lead) -> None:
    desired = np.array([[LO, HI, 1472], [LO + 1, HI - 1, 1472], [LO, HI, 1473],
                        [LO + 3, HI - 3, 1471]])
    sent = lead(desired)[:, :3]
    assert sent.min() >= LO and sent.max() <= HI
    assert sent[0].tolist() == desired[0].tolist()       # unknown position: the pulse itself
