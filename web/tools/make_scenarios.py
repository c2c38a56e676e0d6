"""Write web/build/scenarios.json: the base-attitude scenarios the browser prototype can play.

Run at build time (``make web``) from the project's library, so the page carries the same
trajectories the notebooks use; seeded and deterministic. Each scenario is rows
``[t_s, roll, pitch, yaw]`` (radians) for the emulated GY-87 (linear interpolation between rows,
as the simavr harness's scenario files), with a label, a source line and a ``synthetic`` flag.

* step      synthetic: 20° roll step at 1 s, held (the firmware's filters settle, the arm follows).
* case2     Appendix B's Case II base oscillation (``thesis_lib.studies.case2.case2_base_trajectory``):
            yaw, then pitch, then roll swing by ±0.5 rad; the thesis gives steps k, not times:
            played here at 0.2 s per step.
* broad02   a 20 s segment of BROAD trial 02's optical ground truth (Laidig et al. 2021,
            CC BY 4.0, ``thesis_lib.data.datasets.load_broad``), at 50 Hz, yaw relative to its start.
* sea       sea state 4 from ``thesis_lib.data.sea`` (issue 12), seeded, 60 s at 20 Hz, yaw
            relative to its start, in six degrees of freedom (issue 19): each row also carries
            the specific force (m/s²) and body rates (rad/s) a GY-87 on a 5 m mast above the
            ship's motion centre feels (``ShipMotion.scenario6``), which the page's emulated
            GY-87 plays instead of "at rest"; left out (the JSON says so under ``_skipped``)
            while that module is not in the library.
* envelope  the datasheet test motion (``thesis_lib.data.sea.SinusoidalMotion``: roll 25°/8 s,
            pitch 15°/6 s, yaw 8°/15 s, heave 0.5 g, surge and sway 0.2 g; illustrative), 60 s,
            the same 5 m mast.

Six-degree-of-freedom rows are ``[t_s, roll, pitch, yaw, fx, fy, fz, wx, wy, wz]`` (rad,
m/s², rad/s; body frame), the harness's 10-column scenario rows.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def _rows(t, roll, pitch, yaw):
    return [[round(float(a), 4), round(float(b), 6), round(float(c), 6), round(float(d), 6)]
            for a, b, c, d in zip(t, roll, pitch, yaw)]


def step() -> dict:
    r = np.radians(20.0)
    return {"label": "step: 20° roll at 1 s", "synthetic": True,
            "source": "synthetic, web/tools/make_scenarios.py",
            "rows": [[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [1.05, r, 0.0, 0.0],
                     [30.0, r, 0.0, 0.0]]}


def case2() -> dict:
    from thesis_lib.studies.case2 import case2_base_trajectory
    k, roll, pitch, yaw = case2_base_trajectory()
    t = 1.0 + 0.2 * k
    rows = [[0.0, 0.0, 0.0, 0.0]] + _rows(t, roll, pitch, yaw)
    return {"label": "Case II (Appendix B): yaw, pitch, roll ±0.5 rad, 0.2 s per step",
            "synthetic": True, "source": "thesis_lib.studies.case2.case2_base_trajectory", "rows": rows}


def broad02(seconds: float = 20.0) -> dict:
    from thesis_lib.data import datasets
    tr = datasets.load_broad("broad02")
    ok = tr.valid & tr.movement
    i0 = int(np.argmax(ok))
    sel = np.arange(i0, len(tr.t))
    sel = sel[(tr.t[sel] - tr.t[i0] <= seconds) & tr.valid[sel]]
    step_n = max(1, int(round(tr.sampling_rate / 50.0)))
    sel = sel[::step_n]
    t = tr.t[sel] - tr.t[sel[0]] + 1.0
    yaw = np.unwrap(tr.yaw[sel])
    yaw = yaw - yaw[0]
    yaw = (yaw + np.pi) % (2 * np.pi) - np.pi
    rows = [[0.0, float(tr.roll[sel[0]]), float(tr.pitch[sel[0]]), 0.0]]
    rows += _rows(t, tr.roll[sel], tr.pitch[sel], yaw)
    return {"label": f"BROAD trial 02, {seconds:.0f} s of optical ground truth (50 Hz)",
            "synthetic": False,
            "source": "BROAD (Laidig, Caruso, Cereatti, Seel 2021), CC BY 4.0, "
                      f"{tr.name}, via thesis_lib.data.datasets.load_broad", "rows": rows}


MAST_M = (0.0, 0.0, 5.0)
"""Where the page's GY-87 sits: 5 m above the ship's motion centre (body frame, m)."""


def _rows6(motion, seconds: float, dt_s: float = 0.05) -> list:
    """Six-degree-of-freedom rows from 1 s on (yaw relative to its start), after a row at rest."""
    t, roll, pitch, yaw, f, w = motion.scenario6(seconds, dt_s, lever_arm_m=MAST_M)
    yaw = np.asarray(yaw) - yaw[0]          # body-frame f and w do not depend on the yaw origin
    g = 9.80665
    r0, p0 = float(roll[0]), float(pitch[0])
    rest = [-g * np.sin(p0), g * np.cos(p0) * np.sin(r0), g * np.cos(p0) * np.cos(r0)]
    rows = [[0.0, r0, p0, 0.0] + [round(float(x), 5) for x in rest] + [0.0, 0.0, 0.0]]
    for row, fi, wi in zip(_rows(np.asarray(t) + 1.0, roll, pitch, yaw), f, w):
        rows.append(row + [round(float(x), 5) for x in fi] + [round(float(x), 6) for x in wi])
    return rows


def sea(code: int = 4, seconds: float = 60.0) -> dict:
    from thesis_lib.data import sea as sea_mod  # issue 12's sea-state motions
    motion = sea_mod.for_sea_state(code, seed=1)
    return {"label": f"sea state {code}, {seconds:.0f} s, sensor on a 5 m mast (thesis_lib.data.sea, "
                     "seeded)", "synthetic": True,
            "source": f"synthetic, thesis_lib.data.sea.for_sea_state({code}, seed=1): {motion.describe()}; "
                      f"lever_arm_m={MAST_M}",
            "rows": _rows6(motion, seconds)}


def envelope(seconds: float = 60.0) -> dict:
    from thesis_lib.data import sea as sea_mod
    motion = sea_mod.ShipMotion.envelope()
    return {"label": "datasheet test motion (roll 25°/8 s, pitch 15°/6 s, heave 0.5 g), 5 m mast",
            "synthetic": True,
            "source": f"synthetic, thesis_lib.data.sea.ShipMotion.envelope(): {motion.describe()}; "
                      f"lever_arm_m={MAST_M} (illustrative datasheet-style figures)",
            "rows": _rows6(motion, seconds)}


def main(out: str) -> int:
    scen, skipped = {}, {}
    for name, fn in (("step", step), ("case2", case2), ("broad02", broad02), ("sea", sea),
                     ("envelope", envelope)):
        try:
            scen[name] = fn()
        except (ImportError, KeyError, FileNotFoundError, AttributeError) as e:
            skipped[name] = f"{type(e).__name__}: {e}"
    scen["_skipped"] = skipped
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(scen, separators=(",", ":")))
    print(f"make_scenarios: {out}: {', '.join(k for k in scen if k != '_skipped')}"
          + (f"; skipped {', '.join(skipped)}" if skipped else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "web/build/scenarios.json"))
