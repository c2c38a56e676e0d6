"""Process helpers shared by the end-to-end tests (no process may be left behind)."""
from __future__ import annotations


def pid_alive(pid: int) -> bool:
    """True if ``pid`` names a running (non-zombie) process."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] != "Z"
    except FileNotFoundError:
        return False
