"""Execute a notebook with nbclient without the lost-reply stall (``make reproduce``, tests).

nbclient talks to the kernel through ``jupyter_client``'s asyncio client, which waits for a
message with ``await socket.poll(timeout)`` on a ``zmq.asyncio`` socket. That wait is woken by
the socket's *edge-triggered* ``ZMQ_FD``. Here it sometimes missed the edge: the kernel had
sent ``execute_reply`` and gone idle, and the reply sat unread in the client's shell socket
(``EVENTS`` showed ``POLLIN``), but the poll slept on until its timeout, the cell timeout.
Measured on notebook 01 on this 2-core machine under load (a ``make reproduce`` beside it):
plain nbclient stalled in 3 of 37 runs, this client in 0 of 80. ``tests/test_nbexec.py``
reproduces the mechanism on a bare socket whose edge has been drained. nbval uses the
blocking client (``zmq_poll``, level-triggered) and never stalled.

The cure is to wait in short slices: each new ``poll`` first checks ``EVENTS`` (the level) and
returns at once when a message is already queued, so a missed edge costs at most one slice
instead of the whole cell timeout. The cell timeout itself is unchanged.
"""
from __future__ import annotations

import time
from pathlib import Path
from queue import Empty
from typing import Any, Awaitable, Callable

import nbformat
from nbclient import NotebookClient

#: Longest single wait on a kernel channel, seconds (the worst cost of a missed wake-up).
POLL_SLICE_S = 0.5

GetMsg = Callable[..., Awaitable[dict]]


def sliced_get_msg(get_msg: GetMsg, slice_s: float = POLL_SLICE_S) -> GetMsg:
    """Wrap a channel's async ``get_msg(timeout=...)`` so it never waits longer than ``slice_s``.

    The wrapper keeps the caller's timeout (``None``: wait for ever): it calls ``get_msg``
    again after each empty slice, and raises :class:`queue.Empty` only once the caller's
    deadline has passed.

    Parameters
    ----------
    get_msg : callable
        ``async get_msg(timeout: float | None) -> dict``, raising ``queue.Empty`` on timeout.
    slice_s : float
        The longest single wait, seconds (> 0).
    """
    if not slice_s > 0:
        raise ValueError(f"slice_s must be > 0 s, got {slice_s!r}")

    async def get(timeout: float | None = None) -> dict:
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = slice_s if deadline is None else deadline - time.monotonic()
            try:
                return await get_msg(timeout=max(0.0, min(slice_s, left)))
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise

    return get


class SlicedPollClient(NotebookClient):
    """A :class:`nbclient.NotebookClient` whose shell and IOPub waits are sliced."""

    async def async_start_new_kernel_client(self) -> Any:  # noqa: D102 (nbclient's docstring)
        kc = await super().async_start_new_kernel_client()
        for channel in (kc.shell_channel, kc.iopub_channel):
            channel.get_msg = sliced_get_msg(channel.get_msg)
        return kc


def execute_notebook(nb: nbformat.NotebookNode, cwd: Path, cell_timeout: float,
                     kernel_name: str = "python3") -> nbformat.NotebookNode:
    """Run ``nb`` top to bottom in a fresh kernel started in ``cwd``; outputs land in ``nb``.

    Raises nbclient's ``CellExecutionError`` (a cell raised), ``CellTimeoutError`` (a cell
    took over ``cell_timeout`` seconds) or ``DeadKernelError``.
    """
    SlicedPollClient(nb, timeout=cell_timeout, kernel_name=kernel_name,
                     resources={"metadata": {"path": str(cwd)}}).execute()
    return nb
