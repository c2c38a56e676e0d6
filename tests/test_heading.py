"""Heading from the ship's gyrocompass (issue 19, protocol 3 ``H``/NMEA ``HDT``): the firmware's
sentence parser against pynmea2 (the maintained NMEA package) on random and faulted
sentences, ``qf_heading`` (C) against its numpy mirror, and the emulated prototype with the
twin's gyrocompass: ``HDT_STALE``, and the HDT heading used instead of the magnetometer."""
from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

import pynmea2  # pinned in environment.txt

from thesis_lib.devices import protocol as wire
from thesis_lib.estimators.orientation import qfilter




def _sentence(rng) -> tuple[str, bytes]:
    """A random sentence, valid or with a planted fault; returns (text, bytes fed, '~' = a
    lost byte before the next)."""
    talker = "".join(rng.choice(list("HEGPINXX0123"), 2))
    kind = rng.choice(["HDT"] * 8 + ["ROT", "HDG"])
    r = rng.random()
    if r < 0.5:
        deg = f"{rng.uniform(0, 360):.{rng.integers(0, 4)}f}"
    elif r < 0.6:
        deg = ""                                         # missing value
    elif r < 0.7:
        deg = f"{rng.uniform(360, 1000):.1f}"            # out of range
    elif r < 0.75:
        deg = f"-{rng.uniform(0.01, 10):.2f}"
    elif r < 0.8:
        deg = rng.choice(["12a", "1..2", ".", "+45.5", "7.", ".5", "359.999", "0", "12345678901"])
    else:
        deg = f"{rng.integers(0, 360)}.{rng.integers(0, 100):02d}"
    fields = [deg, "T"]
    f = rng.random()
    if f < 0.08:
        fields = [deg]                                   # missing field
    elif f < 0.12:
        fields = [deg, "M"]
    elif f < 0.15:
        fields = [deg, "T", "x"]
    body = f"{talker}{kind}," + ",".join(fields)
    cs = wire.checksum(body)
    c = rng.random()
    if c < 0.1:
        tail = ""                                        # no checksum
    elif c < 0.2:
        tail = "*" + f"{(int(cs, 16) ^ int(rng.integers(1, 256))):02X}"   # wrong checksum
    elif c < 0.25:
        tail = "*" + cs.lower()
    else:
        tail = "*" + cs
    text = "$" + body + tail
    return text, text.encode()


def _firmware_verdicts(hostcheck, texts, lost_at):
    """Feed each sentence (a gap mark before byte lost_at[i] if >= 0), then 'I' as a
    separator; per sentence: ('hdt', cdeg), ('err', line) or ('none', None)."""
    rows = []
    for i, t in enumerate(texts):
        b = (t + "\r\n").encode()
        hexes = [f"{x:02x}" for x in b]
        if lost_at[i] >= 0:
            hexes.insert(lost_at[i], "~")
        rows.append(f"{10 * i} " + " ".join(hexes) + " 49")       # 0x49 'I'
    out = subprocess.run([str(hostcheck), "proto", "0"], input="\n".join(rows) + "\n",
                         capture_output=True, text=True, check=True).stdout
    chunks, cur = [], []
    for ln in out.splitlines():
        if ln.startswith("I basecomp"):
            chunks.append(cur)
            cur = []
        elif not ln.startswith("#STATE"):
            cur.append(ln)
    assert len(chunks) == len(texts)
    res = []
    for c in chunks:
        assert len(c) <= 1, c                        # one reply at most per sentence
        if not c:
            res.append(("none", None))
        elif c[0].startswith("#HDT "):
            res.append(("hdt", int(c[0].split()[1])))
        else:
            res.append(("err", c[0]))
    return res


def test_hdt_parser_agrees_with_pynmea2(hostcheck) -> None:
    rng = np.random.default_rng(1019)
    texts = [_sentence(rng)[0] for _ in range(600)]
    texts += [wire.hdt_sentence(h) for h in rng.uniform(0, 360, 50)]   # the driver's own
    lost = [-1] * len(texts)
    got = _firmware_verdicts(hostcheck, texts, lost)
    n_ok = 0
    for t, (kind, v) in zip(texts, got):
        ref = wire.parse_hdt(t)                      # pynmea2: checksum, address, fields
        if ref is None:
            assert kind != "hdt", (t, v)
            try:
                msg = pynmea2.parse(t, check=True)
                other = getattr(msg, "sentence_type", None) != "HDT"  # or proprietary $P...
            except pynmea2.ParseError:
                other = False
            if other:                                # a valid sentence of another type
                assert kind == "none", (t, kind, v)
            else:
                assert kind == "err" and t and v.startswith("E ") and " $ " in v, (t, kind, v)
        else:
            n_ok += 1
            assert kind == "hdt" and v == round(ref * 100) % 36000, (t, kind, v, ref)
    assert n_ok > 100


def test_faults_are_refused_with_their_codes(hostcheck) -> None:
    good = wire.hdt_sentence(123.45)
    body = good[1:good.index("*")]
    cases = {good: "#HDT 12345",
             good[:-2] + ("00" if good[-2:] != "00" else "01"): "E 8 $ checksum",
             "$" + body: "E 8 $ checksum",                                   # no checksum
             "$HEHDT,123.45*" + wire.checksum("HEHDT,123.45"): "E 3 $ count",  # missing field
             "$HEHDT,,T*" + wire.checksum("HEHDT,,T"): "E 3 $ count",
             "$HEHDT,360,T*" + wire.checksum("HEHDT,360,T"): "E 4 $ range",
             "$HEHDT,1x,T*" + wire.checksum("HEHDT,1x,T"): "E 2 $ number"}
    texts = list(cases)
    got = _firmware_verdicts(hostcheck, texts, [-1] * len(texts))
    for t, (kind, v) in zip(texts, got):
        want = cases[t]
        assert (f"#HDT {v}" if kind == "hdt" else v) == want, (t, kind, v)
    # a lost byte anywhere in a valid sentence: refused whole (E 9), never taken
    for k in range(1, len(good)):
        (kind, v), = _firmware_verdicts(hostcheck, [good], [k])
        assert kind == "err" and v == "E 9 $ overrun", (k, kind, v)


def test_qf_heading_c_matches_the_mirror() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        yaw = rng.uniform(-math.pi, math.pi)
        dt = rng.choice([0.1, 1.0, 0.05, 5.0])
        init = int(rng.choice([0, 5, qfilter.QF_INIT_STEPS]))
        qc, lpc = qfilter.heading_step_c(q, [0.01, -0.02, 1.0], init, yaw, dt)
        qp = qfilter.heading_step(q, yaw, dt, starting=init < qfilter.QF_INIT_STEPS)
        assert np.allclose(qc, qp, atol=2e-6), (q, yaw, dt, init)
        assert np.allclose(lpc, [0.01, -0.02, 1.0], atol=1e-7)  # lp is not turned (as documented)
    # full gain lands on the heading; a partial one moves the fraction dt / tau of the way
    q = np.array([1.0, 0, 0, 0])
    full = qfilter.heading_step(q, 0.7, 10.0)
    part = qfilter.heading_step(q, 0.7, 0.2)
    yaw = lambda qq: math.atan2(2 * (qq[0] * qq[3] + qq[1] * qq[2]), 1 - 2 * (qq[2] ** 2 + qq[3] ** 2))
    assert yaw(full) == pytest.approx(0.7, abs=1e-12)
    assert yaw(part) == pytest.approx(0.7 * 0.2 / qfilter.QF_TAU_HDT, abs=1e-12)


def test_hdt_sentence_is_pynmea2s() -> None:
    s = wire.hdt_sentence(-10.0)
    msg = pynmea2.parse(s, check=True)
    assert msg.sentence_type == "HDT" and float(msg.heading) == 350.0 and s.startswith("$HEHDT,")
    with pytest.raises(ValueError, match="heading_deg"):
        wire.hdt_sentence(float("nan"))


@pytest.mark.slow
@pytest.mark.parametrize("estimator", [0, 1])
def test_twin_gyrocompass_heading_and_stale_flag(estimator) -> None:
    """With H1 and the twin's gyrocompass reporting 30° (bias) on a ship at yaw 0, both
    estimators take the HDT heading instead of the magnetometer's (yaw -> -30°, NWU);
    without sentences for 1 s HDT_STALE is set, and cleared by the next one."""
    from thesis_lib.devices.prototype import Prototype, wait_device

    with Prototype.open(port="emulated", lockstep=True, seed=3, ack=False) as p:
        wait_device(p, 0.3)
        p.select_estimator(estimator)
        wait_device(p, 2.0)
        a = p.read_attitude()
        assert not a.flags & 1024 and abs(math.degrees(a.yaw)) < 3
        p.select_heading("gyrocompass")
        wait_device(p, 0.1)
        assert p.read_attitude().flags & 1024            # H1, no HDT yet: stale
        p.twin.gyrocompass(10, 0.0, 30.0)
        wait_device(p, 8.0)
        a = p.read_attitude()
        assert not a.flags & 1024
        assert math.degrees(a.yaw) == pytest.approx(-30.0, abs=1.0), math.degrees(a.yaw)
        p.twin.gyrocompass(None)
        wait_device(p, 0.5)
        assert not p.read_attitude().flags & 1024
        wait_device(p, 1.0)
        a = p.read_attitude()
        assert a.flags & 1024 and "HDT_STALE" in a.faults
        assert math.degrees(a.yaw) == pytest.approx(-30.0, abs=1.5)   # gyro-only: held
        p.send_heading(30.0)                              # the driver's own sentence
        wait_device(p, 0.1)
        assert not p.read_attitude().flags & 1024
        p.select_heading("magnetometer")
        wait_device(p, 0.1)
        assert not p.read_attitude().flags & 1024
