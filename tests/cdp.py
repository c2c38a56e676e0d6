"""A minimal Chrome DevTools Protocol client for the book's browser test.

Starts Debian's ``chromium`` headless and offline (no background networking, no component
updates, no sync, a fresh profile), opens pages over ``file://`` and records every request,
console message and exception (``websocket-client``, already pinned, speaks the protocol).
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import websocket

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-default-apps", "--disable-extensions", "--metrics-recording-only",
         "--no-default-browser-check", "--disable-features=Translate,MediaRouter,OptimizationHints",
         "--remote-debugging-port=0", "--window-size=1280,900"]


class Browser:
    """``with Browser() as b: page = b.open(url)``; each call returns what the page did."""

    def __init__(self, timeout: float = 60.0):
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix="chromium_profile_")
        env = dict(os.environ, HOME=self.profile)
        self.proc = subprocess.Popen([CHROMIUM, *FLAGS, f"--user-data-dir={self.profile}",
                                      "about:blank"], stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, text=True, env=env)
        ws_url = None
        end = time.monotonic() + timeout
        lines = []
        while time.monotonic() < end:
            line = self.proc.stderr.readline()
            if not line and self.proc.poll() is not None:
                break
            lines.append(line)
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                ws_url = m.group(1)
                break
        if ws_url is None:
            self.close()
            raise RuntimeError("chromium did not start: " + "".join(lines[-20:]))
        import threading

        self.stderr_tail: list[str] = lines[-50:]
        threading.Thread(target=self._drain, daemon=True).start()   # a full pipe blocks it
        self.ws = websocket.create_connection(ws_url, timeout=timeout, suppress_origin=True)
        self._id = 0
        self._events: list[dict] = []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target,
                                 flatten=True)["sessionId"]
        for domain in ("Page", "Network", "Runtime", "Log"):
            self.call(f"{domain}.enable", session=True)

    def _drain(self) -> None:
        try:
            for line in self.proc.stderr:
                self.stderr_tail = (self.stderr_tail + [line])[-50:]
        except (ValueError, OSError):
            pass

    # ------------------------------------------------------------------ protocol
    def call(self, method: str, session: bool = False, **params):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        end = time.monotonic() + self.timeout
        while time.monotonic() < end:
            r = json.loads(self.ws.recv())
            if r.get("id") == self._id:
                if "error" in r:
                    raise RuntimeError(f"{method}: {r['error']}")
                return r.get("result", {})
            self._events.append(r)
        raise TimeoutError(method)

    def _pump(self, until, timeout: float) -> None:
        end = time.monotonic() + timeout
        while not until():
            if time.monotonic() > end:
                raise TimeoutError("page event")
            self.ws.settimeout(max(0.05, end - time.monotonic()))
            try:
                self._events.append(json.loads(self.ws.recv()))
            except websocket.WebSocketTimeoutException:
                pass
        self.ws.settimeout(self.timeout)

    def evaluate(self, expr: str):
        r = self.call("Runtime.evaluate", session=True, expression=expr, returnByValue=True,
                      awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"evaluate: {r['exceptionDetails']}")
        return r["result"].get("value")

    # ------------------------------------------------------------------ pages
    def open(self, url: str, settle_js: str | None = None, settle_timeout: float = 60.0) -> dict:
        """Navigate to ``url``, wait for load (and for ``settle_js`` to be true); return
        ``{"requests": [...], "console_errors": [...], "exceptions": [...]}``."""
        start = len(self._events)
        self.call("Page.navigate", session=True, url=url)
        self._pump(lambda: any(e.get("method") == "Page.loadEventFired"
                               for e in self._events[start:]), self.timeout)
        if settle_js:                         # poll a JS expression until it is true twice
            end, ok = time.monotonic() + settle_timeout, 0
            while ok < 2:
                ok = ok + 1 if self.evaluate(settle_js) else 0
                if time.monotonic() > end:
                    raise TimeoutError(f"{url}: {settle_js!r} not true within {settle_timeout} s")
                time.sleep(0.1)
        time.sleep(0.2)
        self._pump(lambda: True, 0.1)
        ev = self._events[start:]
        reqs = [e["params"]["request"]["url"] for e in ev
                if e.get("method") == "Network.requestWillBeSent"]
        errors = [e["params"]["entry"] for e in ev if e.get("method") == "Log.entryAdded"
                  and e["params"]["entry"]["level"] == "error"]
        errors += [e["params"] for e in ev if e.get("method") == "Runtime.consoleAPICalled"
                   and e["params"]["type"] == "error"]
        exc = [e["params"]["exceptionDetails"] for e in ev
               if e.get("method") == "Runtime.exceptionThrown"]
        return {"requests": reqs, "console_errors": errors, "exceptions": exc}

    def screenshot(self, path: Path) -> None:
        import base64

        data = self.call("Page.captureScreenshot", session=True, format="png")["data"]
        Path(path).write_bytes(base64.b64decode(data))

    def close(self) -> None:
        try:
            if getattr(self, "ws", None) is not None:
                try:
                    self.call("Browser.close")
                except Exception:     # noqa: BLE001 — the browser may be gone already
                    pass
                self.ws.close()
        finally:
            if self.proc.poll() is None:
                self.proc.terminate()
                try:
                    self.proc.wait(10)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait(10)
            shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
