"""The prototype in the browser (web/): emulation speed in headless chromium beside the simavr
harness's, and page load → firmware banner.

Numbers come from ``web/test/bench_browser.mjs`` (Debian chromium driven by playwright-core,
``web/dist/prototype.html`` from file://): ``paced`` is the page as a reader sees it (the Web
Worker paces itself to the wall clock, so 1 is the most it shows); ``capacity`` asks the worker
for 10× and measures what it reaches (how much headroom the machine has). Both depend on the
machine's load (2 cores shared here); the simavr harness's free-run speed is measured in the
same run, beside them. The page times I2C and the UART as the real bus (100 kHz, 8N1).
"""
from __future__ import annotations

import json
import shutil
import statistics
import subprocess

from bench_twin import emulated_speed
from thesis_lib.paths import ROOT

WEB = ROOT / "web"


def run() -> list[dict]:
    page = WEB / "dist" / "prototype.html"
    if not page.exists() or shutil.which("node") is None:
        raise RuntimeError(f"{page} missing: run `make web` first")
    r = subprocess.run(["node", "test/bench_browser.mjs", str(page), "3"], cwd=WEB,
                       capture_output=True, text=True, timeout=600, check=False)
    if r.returncode:
        raise RuntimeError(f"bench_browser.mjs failed: {r.stderr[-2000:]}")
    b = json.loads(r.stdout.strip().splitlines()[-1])
    harness = statistics.median(emulated_speed(realtime=False))
    load = statistics.median(b["load_ms"])
    paced = statistics.median(b["paced"])
    cap = statistics.median(b["capacity"])
    return [
        {"metric": "emulation speed in chromium, paced (what the page shows)", "value": paced,
         "unit": "emulated s / wall s", "target": ">= 1", "pass": paced >= 0.98,
         "note": f"median of {len(b['paced'])} pages x 3 s: {', '.join(f'{x:.2f}' for x in b['paced'])}"},
        {"metric": "emulation speed in chromium, unpaced capacity", "value": cap,
         "unit": "emulated s / wall s", "target": ">= 1", "pass": cap >= 1.0,
         "note": "worker asked for 10x; " + ", ".join(f"{x:.2f}" for x in b["capacity"])},
        {"metric": "same JS machine in Node 20, free run", "value": b["node"],
         "unit": "emulated s / wall s", "target": "", "pass": None, "note": "no browser"},
        {"metric": "simavr harness (firmware/twin), free run", "value": harness,
         "unit": "emulated s / wall s", "target": "", "pass": None,
         "note": "beside the browser, same machine, same time"},
        {"metric": "page load -> firmware banner in #serial-log", "value": load / 1000.0,
         "unit": "s (median)", "target": "<= 2", "pass": load <= 2000,
         "note": "file://, fresh browser context; " + ", ".join(f"{x / 1000:.2f}" for x in b["load_ms"])},
    ]
