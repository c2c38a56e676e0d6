"""A real board on the desk (issue 22): either magnetometer of a GY-87, the I2C bus clear, and
the calibration kept on the board — exercised on the emulated prototype running the real
firmware (``firmware/twin``, lockstep: results depend on the seed and emulated time only).

References: the attitude the emulated board is set to (independent of the firmware), the
QMC5883L and HMC5883L register maps of their datasheets (modelled in ``firmware/twin/gy87.c``),
the fault flags of ``firmware/PROTOCOL.md``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.devices import twin as twin_mod
from thesis_lib.devices.prototype import DeviceError, Prototype, settle, wait_device


def _angle_err_deg(got, want) -> np.ndarray:
    return np.degrees(np.abs((np.asarray(got) - np.asarray(want) + np.pi) % (2 * np.pi) - np.pi))


@pytest.fixture(scope="module", autouse=True)
def _built():
    twin_mod.build()


@pytest.mark.slow
@pytest.mark.parametrize("chip,line", [("hmc5883l", "HMC5883l connection successful"),
                                       ("qmc5883l", "QMC5883L connection successful")])
def test_boots_and_reads_a_heading_with_either_magnetometer(chip, line):
    att = (math.radians(8.0), math.radians(-12.0), math.radians(-140.0))
    with Prototype.open(port="emulated", lockstep=True, seed=5, attitude=att,
                        magnetometer=chip) as p:
        assert p.banner[2] == line               # the thesis's line with an HMC5883L
        assert p.magnetometer == chip and p.identity["proto"] == "3"
        a, _ = settle(p)
        assert a.flags == 0
        err = _angle_err_deg([a.roll, a.pitch, a.yaw], att)
        assert np.all(err < [1.0, 1.0, 1.5]), (chip, err)
        # a second heading: the yaw follows (the rescaled QMC counts carry the same field)
        p.twin.set_attitude(att[0], att[1], math.radians(60.0))
        wait_device(p, 6.0)
        a = p.read_attitude()
        assert _angle_err_deg(a.yaw, math.radians(60.0)) < 1.5, (chip, a)


@pytest.mark.slow
def test_qmc5883l_faults_raise_the_magnetometer_flags():
    with Prototype.open(port="emulated", lockstep=True, seed=2, magnetometer="qmc5883l") as p:
        wait_device(p, 1.0)
        assert p.status().flags == 0
        for name, bit in (("noack-hmc", 8), ("freeze-hmc", 16), ("mag-overflow", 32)):
            p.status()                            # clear the latched history
            p.twin.fault(name, True)
            wait_device(p, 1.3)                   # frozen needs 50 identical reads
            q = p.status()
            assert q.flags & bit and not q.flags & 0x07, (name, q)
            with pytest.raises(DeviceError):
                p.read_thesis()                   # E 7 R fault
            p.twin.fault(name, False)
            wait_device(p, 1.5)                   # re-initialised within a second
            assert p.status().flags & 0x7F == 0, name


@pytest.mark.slow
def test_no_magnetometer_reports_none():
    with Prototype.open(port="emulated", lockstep=True, seed=2, faults=["noack-hmc"]) as p:
        assert p.banner[2] == "HMC5883l connection failed"
        assert p.magnetometer == "none"


@pytest.mark.slow
def test_bus_clear_frees_a_stuck_sda_at_boot_and_while_running():
    # the MPU6050 holds SDA low from power-on (a read cut off by a reset): the start-up bus
    # clear clocks it out; without it the first transaction would fail and the banner say so
    with Prototype.open(port="emulated", lockstep=True, seed=2, faults=["sda-stuck"]) as p:
        assert p.banner[1:] == ["MPU6050 connection successful", "HMC5883l connection successful"]
        q = p.status()
        assert q.bus_clears == 1 and q.flags == 0 and q.i2c_nacks == 0, q
        # 5 pulses until the emulated slave let go, then the STOP's rising SCL edge
        assert p.twin.stats()["scl_pulses"] == 6
        # while running: one failed read (a NACK, not a timeout), one clear, and on
        p.twin.fault("sda-stuck", True)
        wait_device(p, 0.5)
        q = p.status()
        assert (q.i2c_nacks, q.bus_clears, q.i2c_timeouts) == (1, 2, 0), q
        assert q.flags == 0 and q.latched & 1, q         # MPU_NACK once, latched
        # a bus no clear can free: BUS_STUCK (2048), the sensors flagged, the servos held
        p.twin.fault("sda-stuck-hard", True)
        wait_device(p, 0.5)
        q = p.status()
        assert q.flags & 2048 and q.flags & 1 and "BUS_STUCK" in q.faults, q
        with pytest.raises(DeviceError):
            p.read_thesis()
        p.twin.fault("sda-stuck-hard", False)
        wait_device(p, 1.5)
        q = p.status()
        assert q.flags == 0 and q.latched & 2048, q
        a = p.read_attitude()
        assert a.flags == 0


# ----------------------------------------------------------------------------- calibration
@pytest.mark.slow
@pytest.mark.parametrize("chip,sensors", [("hmc5883l", "ideal"), ("qmc5883l", "clone")])
def test_calibrated_board_reads_heading_within_3_and_tilt_within_1_degree(chip, sensors, tmp_path):
    """Done-when of issue 22: an emulated board whose sensors are not the thesis's (so the
    thesis's constants are wrong for it), after `calibrate level` and `calibrate magnetometer`,
    answers R with the heading within 3° at any heading, roll and pitch within 1°. Reference:
    the attitude the emulated board is set to."""
    from thesis_lib.devices.calibrate import load_calibration
    with Prototype.open(port="emulated", lockstep=True, seed=7, magnetometer=chip,
                        sensors=sensors) as p:
        assert p.status().flags & 512                 # CAL_DEFAULT: the EEPROM is blank
        # before: the thesis's constants on these sensors point the heading far off
        p.twin.set_attitude(0.0, 0.0, math.radians(100.0))
        a, _ = settle(p, max_s=30)
        before = _angle_err_deg(a.yaw, math.radians(100.0))
        p.twin.set_attitude(0.0, 0.0, 0.0)
        wait_device(p, 1.0)
        path = tmp_path / "cal.json"
        lev = p.calibrate_level(3.0, path)
        mag = p.calibrate_magnetometer(25.0, path)
        assert mag.norm_spread < 0.15 < mag.norm_spread_before, mag
        assert p.status().flags & 512 == 0            # a calibration is in use
        saved = load_calibration(path)
        # the JSON holds what the board uses (K replies: counts to 2 decimals)
        assert np.allclose(saved.gyro_bias, lev.calibration.gyro_bias, atol=0.006)
        assert np.allclose(saved.mag_offset, mag.calibration.mag_offset)
        worst = np.zeros(3)
        for deg in ((0, 0, -135), (12, -8, 45), (-15, 10, 170), (6, 14, -80)):
            att = np.radians(deg)
            p.twin.set_attitude(*att)
            settle(p, max_s=30)
            r = p.read_thesis()                        # the thesis's R: 2 decimals of a radian
            worst = np.maximum(worst, _angle_err_deg([r.roll, r.pitch, r.yaw], att))
        assert worst[0] < 1.0 and worst[1] < 1.0 and worst[2] < 3.0, (chip, sensors, worst)
        assert before > 3.0, before                   # the calibration is what made it right
        # kept on the board (K8 wrote the EEPROM): after a reset the record is read back
        p.twin.reset()
        p.handshake()
        assert p.status().flags & 512 == 0
        got = p.read_calibration()
        assert np.allclose(got.soft_iron, saved.soft_iron, atol=1e-6)
        assert np.allclose(got.acc_offset, saved.acc_offset, atol=0.006)


@pytest.mark.slow
def test_magnetometer_calibration_refuses_a_flat_turn_and_changes_nothing():
    from thesis_lib.devices.calibrate import CalibrationError, calibrate_magnetometer
    with Prototype.open(port="emulated", lockstep=True, seed=3) as p:
        before = p.read_calibration()
        t = np.arange(0.0, 12.0, 0.1)
        p.twin.play(t, 0 * t, 0 * t, 2 * np.pi * t / 6.0)   # level, turned round: no tilt
        with pytest.raises(CalibrationError, match=r"missing \+z .*-z .*turn the board over"):
            calibrate_magnetometer(p, 8.0, tumble=False)
        assert p.read_calibration() == before and p.status().flags == 0


@pytest.mark.slow
def test_calibrate_command_line_on_the_emulated_board(tmp_path, capsys):
    from thesis_lib.devices.calibrate import load_calibration
    from thesis_lib.devices.calibrate.cli import main
    path = tmp_path / "cal.json"
    assert main(["level", "--port", "emulated", "--seconds", "2", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "gyro bias" in out and str(path) in out
    cal = load_calibration(path)
    assert cal.mag_offset == (-390.0, 302.0, -302.0)        # the level calibration only
    assert abs(cal.acc_offset[0] - 200.0) < 40.0           # the thesis board's own offset
    assert main(["level", "--port", "/dev/no-such-port", "--json", str(path)]) == 2
    err = capsys.readouterr().err
    assert "/dev/no-such-port" in err and "does not exist" in err
