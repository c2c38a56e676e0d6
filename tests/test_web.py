"""The prototype in the browser (web/): the JS emulator against the simavr harness, the page in a
real browser, and the JS ports against the library. The tests that need the bundle (``make web``,
a prerequisite of ``make test``) are marked slow.

* ``test_js_arm_matches_the_library``: web/src/arm.js (drawing, the page's host-mode IK) against
  ``thesis_lib.arm.kinematics`` / ``thesis_lib.arm.ik.solve_closed_form`` on random vectors.
* ``test_emulators_agree`` (slow): ``node --test web/test/{units,equivalence}.test.mjs`` — the same
  firmware, scenario, host bytes and five GY-87 faults on simavr (lockstep) and on avr8js; serial
  bytes and their emulated times identical, servo pulses within 10 µs, over 12 emulated seconds;
  and ``burst.test.mjs``: 500 commands at once on avr8js never execute a command nobody sent
  (issue 18; the simavr side is ``tests/test_framing.py``); the datasheet sensor model
  (``--sensor-model datasheet``, calibrated or not) gives the firmware the same counts on both
  for a seed; ``gyrocompass.test.mjs``: the ship's gyrocompass feed sends the harness's HDT
  sentences for a seed, and the browser's firmware takes them (``H1``: its heading follows,
  ``HDT_STALE`` clears and comes back when the feed stops).
* ``test_page_in_chromium`` (slow): headless Debian chromium opens ``prototype.html`` from
  file:// — from the built book when ``make book`` has made one, else from ``web/dist`` — and
  the banner appears in ``#serial-log``; no request leaves the machine; no console error; after
  the reader moves the base and target sliders in a pointing mode the decoded servo angles are
  ``solve_closed_form``'s (the reference is computed here, in Python); the gyrocompass checkbox
  sends ``H1`` and keeps ``HDT_STALE`` clear, unticked ``H0``; a screenshot is written
  to ``build/web/prototype.png``.
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import re
import subprocess

import numpy as np
import pytest

from thesis_lib.arm import ik
from thesis_lib.arm.kinematics import Arm
from thesis_lib.paths import ROOT

WEB = ROOT / "web"
NODE = shutil.which("node")


def _need_web():
    """The bundle and toolchain are made by ``make web`` (a prerequisite of ``make test``)."""
    missing = [p for p in (WEB / "node_modules" / "avr8js", WEB / "dist" / "prototype.html")
               if not p.exists()]
    if NODE is None or missing:
        pytest.fail(f"web/ not built ({', '.join(map(str, missing)) or 'node missing'}): run `make web`")


def _node(args, timeout, **kw):
    return subprocess.run([NODE, *args], cwd=WEB, capture_output=True, text=True, timeout=timeout,
                          **kw)


def _base(roll, pitch, yaw):
    """The library's base tuple for a (roll, pitch, yaw) attitude (the package's order)."""
    return (roll, pitch, yaw)


def test_js_arm_matches_the_library():
    if NODE is None:                     # arm.js has no dependency: only node is needed
        pytest.fail("node missing: tools/ensure_system_deps.sh installs nodejs")
    rng = np.random.default_rng(14)
    cases = []
    for _ in range(200):
        theta = rng.uniform(-1.4, 1.4, 3)
        base = rng.uniform(-0.6, 0.6, 3) * np.array([1, 1, 4])
        target = (rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2))
        cases.append({"theta": theta.tolist(), "base": base.tolist(), "target": target})
    script = ("import('./src/arm.js').then((a) => { const cs = JSON.parse(process.argv[1]);"
              " console.log(JSON.stringify(cs.map((c) => ({ p: a.pointing(c.theta, c.base),"
              " f: a.frames(c.theta, c.base)[3], s: a.solveClosedForm(c.target, c.base) })))); })")
    r = _node(["--input-type=module", "-e", script, json.dumps(cases)], 60)
    assert r.returncode == 0, r.stderr
    arm = Arm()
    for c, js in zip(cases, json.loads(r.stdout)):
        base = _base(*c["base"])
        np.testing.assert_allclose(js["p"], arm.pointing(c["theta"], base), atol=1e-12)
        np.testing.assert_allclose(np.array(js["f"]), arm.forward(c["theta"], base), atol=1e-12)
        ref = ik.solve_closed_form(arm, c["target"], base)
        if ref.converged:
            np.testing.assert_allclose(js["s"], ref.theta, atol=1e-12)


@pytest.mark.slow
def test_emulators_agree():
    _need_web()
    r = _node(["--test", "--test-reporter=tap", "test/units.test.mjs", "test/equivalence.test.mjs",
               "test/burst.test.mjs", "test/gyrocompass.test.mjs"], 600)
    assert r.returncode == 0, f"node --test failed:\n{r.stdout[-4000:]}\n{r.stderr[-2000:]}"
    # every node test ran and passed (the count is the files' own: TAP's "# tests N")
    tests = re.search(r"^# tests (\d+)$", r.stdout, re.M)
    assert tests and int(tests.group(1)) >= 12, r.stdout[-2000:]
    assert f"# pass {tests.group(1)}\n" in r.stdout and "# fail 0" in r.stdout, r.stdout[-2000:]


def _page():
    """prototype.html of the built book (``make book`` copies web/dist in) when it is the present
    bundle, else the bundle in web/dist (a stale book copy would test old code)."""
    dist = WEB / "dist" / "prototype.html"
    for cand in sorted((ROOT / "build").glob("book/**/prototype.html")):
        if cand.read_bytes() == dist.read_bytes():
            return cand
    return dist


@pytest.mark.slow
def test_page_in_chromium(tmp_path):
    _need_web()
    chromium = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    if not os.path.exists(chromium):
        pytest.fail(f"{chromium} missing: tools/ensure_system_deps.sh installs Debian's chromium")
    shot = ROOT / "build" / "web" / "prototype.png"
    shot.unlink(missing_ok=True)
    settings = [{"base": [0, 0, 0], "target": [30, 30]},
                {"base": [20, 0, 0], "target": [30, 30]},
                {"base": [-10, 15, 40], "target": [-20, 45]}]
    sp = tmp_path / "settings.json"
    sp.write_text(json.dumps(settings))
    r = _node(["test/browser_check.mjs", str(_page()), str(shot), str(sp)], 400)
    assert r.returncode == 0, f"browser check failed:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    out = json.loads(r.stdout.strip().splitlines()[-1])
    # the firmware's banner (PROTOCOL.md) in the serial monitor
    assert "a\nInitializing I2C devices...\nMPU6050 connection successful\nHMC5883l connection " \
           "successful" in out["banner"], out["banner"]
    # nothing but the page itself and the worker's blob
    foreign = [u for u in out["requests"] if not (u.startswith("file://") or u.startswith("blob:"))]
    assert not foreign, f"requests left the page: {foreign}"
    assert out["errors"] == [], out["errors"]
    assert shot.exists() and shot.stat().st_size > 10_000
    # onboard pointing (protocol 2, T) when the firmware has it; else the thesis's host loop
    onboard = re.search(rb"proto=([0-9]+)", (ROOT / "firmware" / "build" / "basecomp.elf").read_bytes())
    onboard = onboard is not None and int(onboard.group(1)) >= 2
    assert out["mode"] == ("onboard" if onboard else "host"), out["mode"]
    # the step scenario moved the base (20° roll), the fault switch made the MPU6050 silent (Q)
    np.testing.assert_allclose(out["scenario_att"], (math.radians(20), 0, 0), atol=1e-9)
    assert out["fault_flags"][0] & 1 and out["fault_flags"][1] & 1, out["fault_flags"]
    # the ship's gyrocompass checkbox: H1 answered, the HDT feed keeps HDT_STALE (1024) clear,
    # unticked it sends H0 (PROTOCOL.md "H and NMEA HDT")
    gc = out["gyrocompass"]
    assert gc["h1"] and gc["h0"] and not gc["flags"] & 1024, gc
    arm = Arm()
    prev = None
    for s in out["samples"]:
        roll, pitch, yaw = (math.radians(v) for v in s["base"])
        np.testing.assert_allclose(s["att"], (roll, pitch, yaw), atol=1e-9)   # the slider moved
        assert s["flags"] == 0, s
        target = (math.radians(s["target"][0]), -math.radians(s["target"][1]))
        joints = np.array(s["joints"])
        # against the IK at the firmware's own attitude estimate: U truncates to whole degrees,
        # the servo pulse is whole microseconds (0.1°)
        est = ik.solve_closed_form(arm, target, _base(*s["estimate"]))
        assert est.converged
        np.testing.assert_allclose(joints, np.degrees(est.theta), atol=1.15,
                                   err_msg=f"{out['mode']} mode, at the estimate, {s}")
        # against the IK at the true (emulated) base attitude: plus the filters' error
        true = ik.solve_closed_form(arm, target, _base(roll, pitch, yaw))
        np.testing.assert_allclose(joints, np.degrees(true.theta), atol=3.0,
                                   err_msg=f"{out['mode']} mode, at the true attitude, {s}")
        if prev is not None:            # the sliders changed the angles, as the IK says
            dref = np.degrees(true.theta) - prev[1]
            assert np.abs(dref).max() > 5
            np.testing.assert_allclose(joints - prev[0], dref, atol=3.5)
        prev = (joints, np.degrees(true.theta))


# --------------------------------------------------------------------------- the notebook widget

@pytest.mark.slow
def test_widget_carries_the_bundle_and_queues_commands():
    _need_web()
    from thesis_lib.classroom import webwidget
    w = webwidget.PrototypeWidget(seed=3)
    assert w._esm == webwidget.BUNDLE.read_text()
    assert "basecomp" in w._esm or ":1000" in w._esm        # the firmware HEX is inlined
    sent = []
    w.send = sent.append                     # what would go to the browser
    w.serial_write("F")
    w.set_attitude(0.1, -0.2, 0.3)
    w.fault("freeze-hmc", True)
    w.gyrocompass(10, 0.1, 2.0)
    w.gyrocompass(None)
    assert sent == [{"type": "send", "text": "F"}, {"type": "attitude", "att": [0.1, -0.2, 0.3]},
                    {"type": "fault", "name": "freeze-hmc", "on": True},
                    {"type": "gyrocompass", "hz": 10.0, "noise": 0.1, "bias": 2.0},
                    {"type": "gyrocompass", "hz": 0}]
    with pytest.raises(ValueError, match="hz"):
        w.gyrocompass(60)
    with pytest.raises(ValueError, match="sensors"):
        webwidget.PrototypeWidget(sensors="ideal")
    assert webwidget.PrototypeWidget(sensors="datasheet").sensors == "datasheet"
    w._on_front_end_msg(w, {"type": "line", "line": "I basecomp 1.0.0"}, [])
    assert list(w.lines) == ["I basecomp 1.0.0"]
    with pytest.raises(ValueError, match="unknown fault 'smoke'"):
        w.fault("smoke")
    with pytest.raises(ValueError, match="finite"):
        w.set_attitude(math.nan, 0, 0)
    with pytest.raises(ValueError, match="timing"):
        webwidget.PrototypeWidget(timing="fast")


def test_widget_says_how_to_build_a_missing_bundle(monkeypatch, tmp_path):
    from thesis_lib.classroom import webwidget
    monkeypatch.setattr(webwidget, "BUNDLE", tmp_path / "widget.js")
    with pytest.raises(FileNotFoundError, match="make web"):
        webwidget.PrototypeWidget()


@pytest.mark.slow
def test_widget_front_end_in_chromium():
    """dist/widget.js with a stand-in anywidget model: boots, forwards lines, takes commands."""
    _need_web()
    r = _node(["test/widget_check.mjs", "dist/widget.js"], 200)
    assert r.returncode == 0, f"{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["errors"] == [], out["errors"]
    assert [u for u in out["requests"] if not u.startswith("blob:")] == []
    assert out["lines"][:4] == ["a", "Initializing I2C devices...", "MPU6050 connection successful",
                                "HMC5883l connection successful"]
    assert any(line.startswith("I basecomp ") for line in out["lines"])
    assert out["cleanup"] == "function"
