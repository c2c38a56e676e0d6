"""Issue 18, "finite in, physical in" and "clean exits": NaN/inf and unphysical inputs are
refused naming the field or row, a non-ELF firmware is refused at once, the harness's own
message survives into the error, and a script that exits without ``close()`` (or dies of an
exception) leaves no harness process and no ``/tmp/twin_*`` folder and exits normally.

References: the inputs are the issue's (``attitude=(nan, 0, 0)``, ``ShipMotion(hs_m=50)``,
``heading_deg=nan``); the exit status and the process table are the operating system's.
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from proc_util import pid_alive
from thesis_lib.data import sea
from thesis_lib.devices.twin import Twin, TwinError
from thesis_lib.paths import ROOT


def test_twin_refuses_a_non_finite_attitude():
    with pytest.raises(ValueError, match="attitude must be three finite"):
        Twin(attitude=(math.nan, 0.0, 0.0), start=False)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_twin_refuses_a_non_finite_scenario_row(bad):
    t = np.arange(5) * 0.1
    roll = np.zeros(5)
    roll[3] = bad
    with pytest.raises(ValueError, match=r"roll is not finite at row 3"):
        Twin(scenario=(t, roll, np.zeros(5), np.zeros(5)), start=False)


def test_a_scenario_file_with_nan_is_refused_by_the_harness(tmp_path):
    f = tmp_path / "s.txt"
    f.write_text("0 0 0 0\n1 nan 0 0\n")
    with pytest.raises(TwinError, match=r"s.txt:2: field 2 is not a finite number"):
        Twin(scenario=f)


def test_the_harness_message_survives_a_non_monotonic_scenario(tmp_path):
    f = tmp_path / "s.txt"
    f.write_text("0 0 0 0\n1 0 0 0\n1 0 0 0\n")
    with pytest.raises(TwinError, match=r"time 1 does not increase"):
        Twin(scenario=f)


def test_a_non_elf_firmware_is_refused_at_once(tmp_path):
    hexfile = tmp_path / "basecomp.hex"
    hexfile.write_text(":100000000C9434000C945C000C945C000C945C00B4\n")
    with pytest.raises(TwinError, match="not an ELF"):
        Twin(elf=hexfile, start=False)
    elf = Path(sys.executable).resolve()                    # an ELF for this host, not AVR
    if elf.read_bytes()[:4] == b"\x7fELF":
        with pytest.raises(TwinError, match="another machine"):
            Twin(elf=elf, start=False)


@pytest.mark.parametrize("field", ["heading_deg", "heading_to_waves_deg", "speed_m_s", "gamma"])
def test_ship_motion_refuses_non_finite_fields(field):
    with pytest.raises(ValueError, match=field):
        sea.ShipMotion(hs_m=1.0, tp_s=8.0, **{field: math.nan})


def test_ship_motion_refuses_roll_beyond_its_linear_range():
    with pytest.raises(ValueError, match=r"significant roll amplitude of \d+ deg, beyond the linear"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sea.ShipMotion(hs_m=50.0, tp_s=10.0)
    # the roll it refuses is what the model would give (independently: 2 sigma of a record)
    m = sea.ShipMotion(hs_m=3.25, tp_s=9.7, heading_to_waves_deg=90.0, seed=4)
    sig = 2.0 * np.degrees(np.std(m.attitude(np.arange(0.0, 3600.0, 0.2))[:, 0]))
    assert sig < sea.ROLL_LINEAR_MAX_DEG


def test_ship_motion_warns_beyond_the_sea_state_table():
    with pytest.warns(UserWarning, match=r"beyond the sea-state table"):
        sea.ShipMotion(hs_m=7.0, tp_s=14.0, heading_to_waves_deg=0.0)


_SCRIPT = textwrap.dedent("""
    import sys
    from thesis_lib.devices.prototype import Prototype
    p = Prototype.open("emulated", lockstep=True, seed=2)
    p.read_attitude()
    print(p.twin.pid, p.twin._tmp, flush=True)
    if sys.argv[1] == "raise":
        raise RuntimeError("uncaught on purpose")
""")


@pytest.mark.slow
@pytest.mark.parametrize("how", ["exit", "raise"])
def test_a_script_that_never_closes_exits_cleanly(tmp_path, how):
    script = tmp_path / "s.py"
    script.write_text(_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, str(script), how], capture_output=True, text=True,
                       timeout=120, env=env)
    assert r.returncode == (0 if how == "exit" else 1), r.stderr[-2000:]
    assert "Fatal Python error" not in r.stderr
    pid, tmp = r.stdout.split()
    assert not pid_alive(int(pid)), "harness left running"
    assert not Path(tmp).exists(), f"{tmp} left behind"


@pytest.mark.slow
def test_firmware_flags_a_saturated_gyro_and_holds(tmp_path):
    """The issue's NaN attitude reached the firmware as gyro counts stuck at -32768 with no
    fault flag; now such a reading (any MPU6050 word at full scale, or no gravity) sets
    SATURATED (bit 8): the filters hold and R answers E 7 (PROTOCOL.md "Flags")."""
    from thesis_lib.devices.prototype import DeviceError, Prototype
    rng = np.random.default_rng(3)                       # synthetic counts, seeded
    t = np.arange(0.0, 6.0, 0.005)
    rows = np.column_stack([t, rng.integers(-60, 60, (t.size, 2)),
                            16384 + rng.integers(-60, 60, t.size),
                            rng.integers(-4, 4, (t.size, 3)), 300 + rng.integers(-3, 3, (t.size, 3))])
    # gyro z beyond the firmware's +-2000 deg/s from t = 3 s (counts at the thesis's range, a real
    # chip's 131 LSB/(deg/s): the emulated chip reads the full-scale word -32768 there)
    from thesis_lib.core import hardware
    rows[t >= 3.0, 6] = -1.1 * hardware.FIRMWARE_GYRO_FULL_SCALE_DPS * 131
    f = tmp_path / "counts.txt"
    np.savetxt(f, rows, fmt=["%.3f"] + ["%d"] * 9)
    with Prototype.open("emulated", lockstep=True, counts=f) as p:
        p.wait_device(1.0)
        assert p.status().flags & 256 == 0
        p.read_thesis()
        p.wait_device(3.0)
        st = p.status()
        assert "SATURATED" in st.faults and st.latched & 256
        with pytest.raises(DeviceError, match="E 7 R fault"):
            p.read_thesis()


@pytest.mark.slow
def test_a_killed_owner_leaves_no_folder_behind(tmp_path):
    """SIGKILL leaves no time for a finalizer: the harness follows its parent (PDEATHSIG)
    and the next Twin removes the dead owner's folder."""
    import signal
    import time
    script = tmp_path / "k.py"
    script.write_text(textwrap.dedent("""
        import time
        from thesis_lib.devices.twin import Twin
        t = Twin(lockstep=True)
        print(t.pid, t._tmp, flush=True)
        time.sleep(60)
    """))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True, env=env)
    pid, tmp = p.stdout.readline().split()
    p.send_signal(signal.SIGKILL)
    p.wait(10)
    end = time.monotonic() + 10
    while pid_alive(int(pid)) and time.monotonic() < end:
        time.sleep(0.05)
    assert not pid_alive(int(pid)), "harness survived its parent"
    assert Path(tmp).exists()                              # nothing could remove it yet
    with Twin(start=False):
        pass
    assert not Path(tmp).exists()


def test_prototype_refuses_a_nan_attitude_and_leaves_nothing():
    from thesis_lib.devices.prototype import Prototype
    import tempfile
    before = set(Path(tempfile.gettempdir()).glob("twin_*"))
    with pytest.raises(ValueError, match="finite"):
        Prototype.open("emulated", attitude=(math.nan, 0.0, 0.0))
    assert set(Path(tempfile.gettempdir()).glob("twin_*")) <= before


@pytest.mark.parametrize("kw", [{"noise": (60, math.nan, 3)}, {"gyro_bias": (0, math.inf, 0)},
                                {"target": (0.0, math.nan)}])
def test_twin_refuses_non_finite_options(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        Twin(start=False, **kw)
