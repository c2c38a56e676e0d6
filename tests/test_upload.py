"""Finding the board and flashing it: the logic of ``make upload`` and ``Prototype.open()``
against fake ``serial.tools.list_ports`` entries and a fake avrdude (fast).

References: the USB IDs of ``../shared/ECOSYSTEM_FACTS.md`` ("A real board") written out here,
the Intel HEX format (records built here with their own checksums), avrdude's command line as
the issue gives it.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path
from types import SimpleNamespace

import pytest

from thesis_lib.devices import ports, upload
from thesis_lib.devices.ports import (BoardNotFoundError, PortPermissionError,
                                      SeveralBoardsError, WrongBoardError)
from thesis_lib.devices.upload import UploadError


def entry(device, vid=None, pid=None, description="n/a", serial_number=None):
    """A ``serial.tools.list_ports`` entry (the attributes the code reads)."""
    return SimpleNamespace(device=device, vid=vid, pid=pid, description=description,
                           serial_number=serial_number)


UNO_R3 = entry("/dev/ttyACM0", 0x2341, 0x0043, "Arduino Uno", "8503631")
CH340 = entry("/dev/ttyUSB0", 0x1A86, 0x7523, "USB2.0-Serial")
R4_MINIMA = entry("/dev/ttyACM1", 0x2341, 0x1002, "UNO R4 Minima")
R4_WIFI = entry("/dev/ttyACM2", 0x2341, 0x0069, "UNO R4 WiFi")
BT = entry("/dev/ttyS0", None, None, "ttyS0")
MOUSE = entry("/dev/ttyACM5", 0x046D, 0xC52B, "some CDC device")


@pytest.mark.parametrize("vidpid", ["2341:0043", "2341:0001", "2A03:0043", "1A86:7523",
                                    "0403:6001"])
def test_every_atmega328p_bridge_is_found(vidpid):
    v, p = (int(x, 16) for x in vidpid.split(":"))
    assert ports.find_board([BT, entry("/dev/ttyX", v, p), MOUSE]) == "/dev/ttyX"
    assert ports.boards([entry("/dev/ttyX", v, p)])[0].usb_id == vidpid


def test_no_board_lists_what_is_attached():
    with pytest.raises(BoardNotFoundError) as e:
        ports.find_board([BT, MOUSE])
    msg = str(e.value)
    assert "/dev/ttyS0" in msg and "046D:C52B" in msg and "2341:0043" in msg
    with pytest.raises(BoardNotFoundError, match="no serial ports at all"):
        ports.find_board([])


def test_several_boards_are_listed_not_guessed():
    with pytest.raises(SeveralBoardsError) as e:
        ports.find_board([CH340, UNO_R3, BT])
    msg = str(e.value)
    assert "/dev/ttyACM0" in msg and "/dev/ttyUSB0" in msg and "/dev/ttyS0" not in msg
    assert "PORT=" in msg


@pytest.mark.parametrize("r4", [R4_MINIMA, R4_WIFI])
def test_an_uno_r4_is_named_as_the_wrong_board(r4):
    with pytest.raises(WrongBoardError, match="ARM"):
        ports.find_board([r4, BT])
    # given by name, it is refused too; an UNO beside it is still found
    with pytest.raises(WrongBoardError, match=r4.device):
        ports.check_port(r4.device, [r4])
    assert ports.find_board([r4, UNO_R3]) == UNO_R3.device


def test_listing_gives_a_verdict_per_port():
    text = ports.describe([UNO_R3, R4_WIFI, BT])
    lines = text.splitlines()
    assert len(lines) == 3
    assert "runs the firmware" in next(l for l in lines if "ttyACM0" in l)
    assert "NOT an ATmega328P" in next(l for l in lines if "ttyACM2" in l)
    assert "serial 8503631" in text
    assert "no serial ports found" in ports.describe([])


def test_permission_denied_names_the_dialout_fix(tmp_path):
    dev = tmp_path / "ttyACM9"
    dev.write_text("")
    with pytest.raises(PortPermissionError) as e:
        ports.check_port(str(dev), [], access=lambda p, m: False)
    assert "sudo usermod -aG dialout $USER" in str(e.value) and "log out" in str(e.value)
    assert isinstance(e.value, PermissionError)
    assert ports.check_port(str(dev), [], access=lambda p, m: True) == str(dev)
    with pytest.raises(BoardNotFoundError, match="does not exist"):
        ports.check_port(str(tmp_path / "nope"), [])


def test_permission_errors_are_recognised():
    assert ports.is_permission_error(PermissionError(13, "Permission denied"))
    assert ports.is_permission_error(OSError("could not open port /dev/ttyACM0: [Errno 13] "
                                             "Permission denied: '/dev/ttyACM0'"))
    assert not ports.is_permission_error(OSError(2, "No such file or directory"))


def test_a_pty_passes_the_port_check():
    master, slave = os.openpty()
    try:
        name = os.ttyname(slave)
        assert ports.check_port(name, [UNO_R3]) == name
    finally:
        os.close(master)
        os.close(slave)


# ---------------------------------------------------------------- Intel HEX and avrdude
def hex_record(addr: int, data: bytes, rtype: int = 0) -> str:
    raw = bytes([len(data)]) + addr.to_bytes(2, "big") + bytes([rtype]) + data
    return ":" + (raw + bytes([(-sum(raw)) & 0xFF])).hex().upper()


def write_hex(path: Path, top: int) -> Path:
    recs = [hex_record(0, bytes(16)), hex_record(top - 16, bytes(range(16))),
            ":00000001FF"]
    path.write_text("\n".join(recs) + "\n")
    return path


def test_hex_extent_against_records_built_here(tmp_path):
    assert upload.hex_extent(write_hex(tmp_path / "a.hex", 0x6C04)) == 0x6C04
    # an extended segment address record moves the base
    p = tmp_path / "b.hex"
    p.write_text("\n".join([hex_record(0, b"\x10\x00", 2), hex_record(0x10, bytes(4)),
                            ":00000001FF"]) + "\n")
    assert upload.hex_extent(p) == 0x10000 + 0x14
    bad = tmp_path / "bad.hex"
    bad.write_text(hex_record(0, bytes(4))[:-2] + "00\n")
    with pytest.raises(UploadError, match=r"bad\.hex:1: bad length or checksum"):
        upload.hex_extent(bad)
    bad.write_text("hello\n")
    with pytest.raises(UploadError, match=r"bad\.hex:1: not an Intel HEX"):
        upload.hex_extent(bad)


def test_the_real_optiboot_image_sits_above_the_application_limit():
    """Debian's optiboot loads at 0x7E00 = APP_FLASH_MAX: the limit the budget uses."""
    opti = Path("/usr/share/arduino/hardware/arduino/avr/bootloaders/optiboot/"
                "optiboot_atmega328.hex")
    text = opti.read_text().splitlines()
    first = bytes.fromhex(text[0][1:])
    assert int.from_bytes(first[1:3], "big") == upload.APP_FLASH_MAX == 0x7E00
    # this build (532 B) spills 20 B past 0x8000: appStart lies beyond the 32 KiB (twin/boot.c)
    assert upload.hex_extent(opti) == 0x8014


class FakeAvrdude:
    def __init__(self, rc=0, out=""):
        self.rc, self.out, self.calls = rc, out, []

    def __call__(self, cmd, **kw):
        self.calls.append(cmd)
        return subprocess.CompletedProcess(cmd, self.rc, "", self.out)


OK_OUT = ("avrdude: AVR device initialized and ready to accept instructions\n"
          "avrdude: writing 27652 bytes flash ...\n"
          "avrdude: 27652 bytes of flash verified\n\navrdude done.  Thank you.\n")


def test_upload_runs_the_issues_avrdude_line_on_the_found_board(tmp_path):
    hx = write_hex(tmp_path / "fw.hex", 27652)
    fake = FakeAvrdude(0, OK_OUT)
    res = upload.upload(None, hx, ports=[BT, UNO_R3], run=fake)
    assert fake.calls == [["avrdude", "-c", "arduino", "-p", "m328p", "-P", "/dev/ttyACM0",
                           "-b", "115200", "-U", f"flash:w:{hx}:i"]]
    assert res.bytes_written == 27652 and res.port == "/dev/ttyACM0"
    upload.upload(None, hx, ports=[CH340], run=fake, variant="nano-old")
    assert fake.calls[-1][fake.calls[-1].index("-b") + 1] == "57600"
    with pytest.raises(UploadError, match="unknown VARIANT"):
        upload.upload(None, hx, ports=[CH340], run=fake, variant="mega")


def test_upload_refuses_what_it_must_not_flash(tmp_path):
    fake = FakeAvrdude(0, OK_OUT)
    with pytest.raises(UploadError, match="overwrite optiboot"):
        upload.upload(None, write_hex(tmp_path / "big.hex", 32256 + 16), ports=[UNO_R3],
                      run=fake)
    hx = write_hex(tmp_path / "fw.hex", 32256)          # exactly full: allowed
    with pytest.raises(WrongBoardError):
        upload.upload(None, hx, ports=[R4_MINIMA], run=fake)
    with pytest.raises(SeveralBoardsError):
        upload.upload(None, hx, ports=[UNO_R3, CH340], run=fake)
    assert fake.calls == []
    assert upload.upload(None, hx, ports=[UNO_R3], run=fake).bytes_written == 27652


@pytest.mark.parametrize("out, hint", [
    ("avrdude: stk500_recv(): programmer is not responding\navrdude: stk500_getsync() "
     "attempt 10 of 10: not in sync: resp=0x00\n", "bootloader did not answer"),
    ("avrdude: ser_open(): can't open device \"/dev/ttyACM0\": No such file or directory\n",
     "unplugged"),
])
def test_avrdude_failures_say_what_to_do(tmp_path, out, hint):
    hx = write_hex(tmp_path / "fw.hex", 1024)
    with pytest.raises(UploadError, match=hint) as e:
        upload.upload(None, hx, ports=[UNO_R3], run=FakeAvrdude(1, out))
    assert "exit 1" in str(e.value)


def test_avrdude_permission_denied_names_dialout(tmp_path):
    hx = write_hex(tmp_path / "fw.hex", 1024)
    out = ("avrdude: ser_open(): can't open device \"/dev/ttyACM0\": Permission denied\n")
    with pytest.raises(PortPermissionError, match="usermod -aG dialout"):
        upload.upload(None, hx, ports=[UNO_R3], run=FakeAvrdude(1, out))


def test_cli_lists_and_reports_errors(capsys, monkeypatch):
    monkeypatch.setattr(ports, "list_ports", lambda: [UNO_R3, R4_WIFI])
    assert upload.main(["--list"]) == 0
    out = capsys.readouterr().out
    assert "ttyACM0" in out and "NOT an ATmega328P" in out
    monkeypatch.setattr(ports, "list_ports", lambda: [])
    assert upload.main([]) == 1
    assert "no Arduino UNO" in capsys.readouterr().err


# ---------------------------------------------------------------- Prototype.open() finds it
def test_prototype_open_without_a_port_finds_the_board(monkeypatch):
    from test_prototype import FAST, FakeDevice

    from thesis_lib.devices.prototype import Prototype

    d = FakeDevice()
    monkeypatch.setattr(ports, "list_ports", lambda: [BT, entry(d.port, 0x2341, 0x0043)])
    with Prototype.open(**FAST) as p:
        assert p.port == d.port and p.identity["name"] == "basecomp"
    monkeypatch.setattr(ports, "list_ports", lambda: [BT, R4_WIFI])
    with pytest.raises(WrongBoardError, match="UNO R4"):
        Prototype.open(**FAST)
    monkeypatch.setattr(ports, "list_ports", lambda: [UNO_R3, CH340])
    with pytest.raises(SeveralBoardsError):
        Prototype.open(**FAST)


def test_prototype_cli_lists_the_ports(monkeypatch, capsys):
    from thesis_lib.devices import prototype

    monkeypatch.setattr(ports, "list_ports", lambda: [CH340])
    assert prototype.main(["--list"]) == 0
    assert "/dev/ttyUSB0  1A86:7523" in capsys.readouterr().out
    monkeypatch.setattr(ports, "list_ports", lambda: [])
    assert prototype.main([]) == 1
    assert "no Arduino UNO" in capsys.readouterr().err


def test_python_m_thesis_lib_prototype_runs_the_module():
    import sys

    from thesis_lib.paths import ROOT

    r = subprocess.run([sys.executable, "-m", "thesis_lib.prototype", "--help"], cwd=ROOT,
                       capture_output=True, text=True, timeout=60,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.returncode == 0 and "--list" in r.stdout, r.stderr


def test_sync_attempts_reach_the_command_line():
    cmd = upload.avrdude_command("/dev/ttyACM0", "x.hex", attempts=3)
    assert cmd[cmd.index("-x") + 1] == "attempts=3" and cmd[-1] == "flash:w:x.hex:i"
    assert "-x" not in upload.avrdude_command("/dev/ttyACM0", "x.hex")
