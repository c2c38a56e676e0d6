"""One home per hardware fact: ``firmware/hardware.json`` and every copy of it.

The servo law and the emulated GY-87 are defined once; Python reads the JSON, C and
JavaScript include files generated from it. These tests fail when a copy drifts:

* the generated ``hw_facts.h`` / ``hw_facts.js`` are what ``tools/hardware_facts.py`` writes;
* the values each language actually sees (a C program compiled against the header, node
  importing the module, the Python readers) equal the JSON;
* the places that used to carry their own copy (servo_map.h, the harness, its servo model and
  GY-87, the browser's machine and GY-87, the twin's Python side, notebook 07's reference,
  the synthetic sensor model) no longer write the numbers themselves;
* the servo law behaves the same in C (``hostcheck servo``, in ``test_firmware.py``) and here.
"""
from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from thesis_lib.core import hardware
from thesis_lib.paths import FIRMWARE, ROOT

FACTS = json.loads((FIRMWARE / "hardware.json").read_text(encoding="utf-8"))
sys.path.insert(0, str(ROOT / "tools"))
import hardware_facts as gen  # noqa: E402


def flat() -> dict[str, object]:
    return dict(gen.facts())


def test_generated_files_are_current():
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "hardware_facts.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_generator_refuses_a_bad_fact(tmp_path):
    bad = tmp_path / "hardware.json"
    bad.write_text(json.dumps({"servo": {"min_us": "544"}}))
    with pytest.raises(SystemExit, match="servo.min_us must be a number"):
        gen.facts(bad)
    bad.write_text('{"servo": {"min_us": 544,}}')
    with pytest.raises(SystemExit, match=r"hardware.json:1:"):
        gen.facts(bad)


def test_c_sees_the_json(tmp_path):
    """A C program compiled against hw_facts.h prints every scalar fact; they equal the JSON."""
    scalars = {k: v for k, v in flat().items() if not isinstance(v, list)}
    vectors = {k: v for k, v in flat().items() if isinstance(v, list) and len(v) == 3}
    body = "\n".join(f'  printf("{k} %.17g\\n", (double)({k}));' for k in scalars)
    body += "\n" + "\n".join(f'  printf("{k}_{a} %.17g\\n", (double)({k}_{a}));'
                             for k in vectors for a in "XYZ")
    src = tmp_path / "facts.c"
    src.write_text(f'#include <stdio.h>\n#include "hw_facts.h"\nint main(void) {{\n{body}\n'
                   "  return 0;\n}\n")
    exe = tmp_path / "facts"
    subprocess.run(["cc", "-I", str(FIRMWARE / "basecomp"), "-o", str(exe), str(src)], check=True)
    seen = dict(line.split() for line in subprocess.run(
        [str(exe)], capture_output=True, text=True, check=True).stdout.splitlines())
    for k, v in scalars.items():
        assert float(seen[k]) == float(v), k
    for k, v in vectors.items():
        for a, x in zip("XYZ", v):
            assert float(seen[f"{k}_{a}"]) == float(x), (k, a)


def test_javascript_sees_the_json():
    script = ("import * as H from './web/src/hw_facts.js';"
              "console.log(JSON.stringify(Object.fromEntries(Object.entries(H))));")
    out = subprocess.run(["node", "--input-type=module", "-e", script], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == flat()


def test_gyro_sensitivity_is_the_datasheets_and_one_definition():
    """The gyro's counts per rad/s (derived, not stored) is the MPU6050 datasheet's 131 LSB/(°/s)
    at ±250 °/s (PS-MPU-6000A Table 6.1, written here) × 180/π, the same in C, JS and Python, and
    the emulated noise and bias bound keep their former physical size (4 and 60 counts at the
    former 2500 counts per rad/s)."""
    from thesis_lib.data import conditioning

    want = 131.0 * 180.0 / math.pi
    assert "gyro_counts_per_rad_s" not in FACTS["gy87"]        # derived from the mpu6050 table
    assert flat()["HW_GY87_GYRO_COUNTS_PER_RAD_S"] == pytest.approx(want, rel=1e-15)
    assert hardware.GYRO_COUNTS_PER_RAD_S == flat()["HW_GY87_GYRO_COUNTS_PER_RAD_S"]
    assert hardware.GY87["gyro_counts_per_rad_s"] == hardware.GYRO_COUNTS_PER_RAD_S
    assert conditioning.FIRMWARE_COUNTS.gyr_gain == (want,) * 3
    assert conditioning.FIRMWARE_WORDS.gyr_gain == pytest.approx((want / 8,) * 3, rel=1e-15)
    assert conditioning.SKETCH.gyr_gain == (2500,) * 3            # the thesis's data keep it
    gy = FACTS["gy87"]
    assert math.degrees(gy["noise_gyro_counts"] / want) == pytest.approx(
        math.degrees(4.0 / 2500), rel=1e-4)
    assert math.degrees(gy["gyro_bias_max_counts"] / want) == pytest.approx(
        math.degrees(60.0 / 2500), rel=1e-4)


def test_python_readers_are_the_json():
    from thesis_lib.data.synthetic import SensorModel
    from thesis_lib.devices import twin

    servo, gy = FACTS["servo"], FACTS["gy87"]
    assert (hardware.SERVO_MIN_US, hardware.SERVO_MAX_US) == (servo["min_us"], servo["max_us"])
    assert (twin.SERVO_MIN_US, twin.SERVO_MAX_US) == (servo["min_us"], servo["max_us"])
    assert twin.SERVO_TAU_S == servo["tau_s"] and twin.SERVO_DEADBAND_US == servo["deadband_us"]
    assert twin.hs422_speed_dps(4.8) == pytest.approx(60 / servo["speed_s_per_60deg_at_4v8"])
    assert twin.hs422_speed_dps(6.0) == pytest.approx(60 / servo["speed_s_per_60deg_at_6v0"])
    assert SensorModel().inclination == pytest.approx(math.radians(gy["field_inclination_deg"]))
    real = FACTS["gy87_measured"]
    assert SensorModel().acc_noise[2] == pytest.approx(real["noise_acc_counts"][2]
                                                       / real["acc_counts_per_g"])


def test_servo_law_inverse_round_trips():
    """Pulse width of every joint command and back (the law and its inverse agree)."""
    th = np.arange(-90, 91)
    w = hardware.servo_pulse_us(th)
    assert w[0] == FACTS["servo"]["max_us"] and w[-1] == FACTS["servo"]["min_us"]
    back = hardware.joint_from_width(w)
    assert np.all(np.abs(back - th) < 180 / (FACTS["servo"]["max_us"] - FACTS["servo"]["min_us"]))


# The datasheet sensor model's figures (section gy87_datasheet) and the HMC5883L's gain table
# (section hmc5883l), once literals of gy87.c: the twin and the browser read them from the JSON.
DATASHEET_COPIES = ("0.005", "400e-6", "0.0004", "0.002", "0.001", "0.050", "0.080", "355.0",
                    "1370", "1370.0", "1090", "0.75")
# The former copies: their code (comments and strings left out) must not write the numbers.
COPIES = {
    "firmware/basecomp/servo_map.h": ("544", "2400"),
    "firmware/twin/twin.c": ("= 544", "= 2400", "servo_tau_s = 0.03", "servo_deadband_us = 8.0"),
    "firmware/twin/servo_model.c": ("0.21", "0.16"),
    "firmware/twin/gy87.c": ("16400", "16500", "16600", "2500.0", "354.0", "365.0", "348.0",
                             "-36.0", "60.0", "2500", "7505", "7505.7", "131", "180.14",
                             "9.80665", *DATASHEET_COPIES),
    "web/src/gy87.js": ("16400", "16500", "16600", "2500.0", "354.0", "365.0", "348.0", "-36.0",
                        "60.0", "2500", "7505", "7505.7", "131", "180.14", "9.80665",
                        *DATASHEET_COPIES),
    "firmware/basecomp/attitude.cpp": ("2500", "2500.0f", "7505", "7505.7f", "131"),
    "thesis_lib/data/conditioning.py": ("7505", "7505.7"),
    "web/src/machine.js": ("544", "2400"),
    "thesis_lib/devices/twin/harness.py": ("544", "2400", "0.21", "0.16"),
    "thesis_lib/classroom/nb07.py": ("544", "2400"),
    "thesis_lib/data/synthetic.py": ("16384", "131", "-38", "-36"),
    # standard gravity (section units), once written in six places
    "firmware/basecomp/lever_arm.h": ("9.80665f", "9.80665"),
    "thesis_lib/sensors/mems.py": ("9.80665",),
    "thesis_lib/data/sea.py": ("9.80665",),
    "thesis_lib/estimators/orientation/packages.py": ("9.80665",),
    "thesis_lib/studies/qfilter_replay.py": ("9.80665",),
    "thesis_lib/studies/estimators.py": ("9.80665",),
    "thesis_lib/classroom/nb10.py": ("9.80665",),
}


def _code_only(text: str, path: str) -> str:
    if path.endswith(".py"):
        text = re.sub(r'("""|\'\'\')(?:.|\n)*?\1', "", text)
        text = re.sub(r"#.*", "", text)
        text = re.sub(r'"[^"\n]*"|\'[^\'\n]*\'', '""', text)
    else:
        text = re.sub(r"/\*(?:.|\n)*?\*/", "", text)
        text = re.sub(r"//.*", "", text)
        text = re.sub(r'"(?:\\.|[^"\\\n])*"', '""', text)
    return text


@pytest.mark.parametrize("path", sorted(COPIES))
def test_former_copies_read_the_one_definition(path):
    code = _code_only((ROOT / path).read_text(encoding="utf-8"), path)
    found = [lit for lit in COPIES[path] if re.search(rf"(?<![\w.]){re.escape(lit)}(?![\w])", code)]
    assert not found, f"{path} writes {found} itself: read it from firmware/hardware.json"


def test_drift_is_caught(tmp_path):
    """The literal scan is not vacuous: a planted copy of the pulse law is found."""
    planted = "#define SERVO_MIN_US 544  /* a stray copy */\n"
    code = _code_only(planted, "x.h")
    assert re.search(r"(?<![\w.])544(?![\w])", code)


def test_browser_thesis_calibration_record_is_the_firmware_record():
    """The browser's emulated thesis board carries the same EEPROM calibration record as the
    simavr twin (Python's encoder of the firmware's record, the thesis's values)."""
    from thesis_lib.data.conditioning import THESIS_BOARD
    from thesis_lib.devices.calibrate import encode_record

    script = ("import { thesisCalibrationRecord } from './web/src/calibration.js';"
              "console.log(Buffer.from(thesisCalibrationRecord()).toString('hex'));")
    out = subprocess.run(["node", "--input-type=module", "-e", script], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out == encode_record(THESIS_BOARD).hex()
