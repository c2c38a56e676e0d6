"""tools/nbexec.py: notebook execution that survives a missed zmq wake-up.

The first test reproduces the failure on a real ``zmq.asyncio`` socket: once the socket's
edge-triggered FD has been drained (here by reading ``EVENTS`` from a plain shadow of the
socket, which is what any other reader of ``EVENTS`` does), ``await socket.poll(timeout)``
stays asleep until its timeout although a message is queued. The next tests show the sliced
wait returning that message after one slice, keeping the caller's deadline, and the last one
runs a notebook with an ``interact`` widget through a real kernel.
"""
from __future__ import annotations

import asyncio
from queue import Empty

import pytest

from script_util import load_script

nbexec = load_script("tools/nbexec.py")


async def _pair_with_drained_edge():
    """A connected inproc PAIR whose receiver has a message queued but no FD edge left."""
    import zmq
    import zmq.asyncio

    ctx = zmq.asyncio.Context()
    tx, rx = ctx.socket(zmq.PAIR), ctx.socket(zmq.PAIR)
    tx.bind("inproc://nbexec-test")
    rx.connect("inproc://nbexec-test")
    raw_tx, raw_rx = zmq.Socket.shadow(tx.underlying), zmq.Socket.shadow(rx.underlying)
    raw_tx.send(b"warm-up")
    assert await rx.recv() == b"warm-up"
    return ctx, tx, rx, raw_tx, raw_rx


def _get_msg_of(rx):
    """A channel-like ``get_msg(timeout)`` over ``rx`` (as jupyter_client's async channel)."""
    async def get_msg(timeout=None):
        ready = await rx.poll(None if timeout is None else int(timeout * 1000))
        if not ready:
            raise Empty
        return {"frames": await rx.recv_multipart()}
    return get_msg


def test_plain_async_poll_sleeps_through_a_queued_message():
    import zmq

    async def run():
        ctx, tx, rx, raw_tx, raw_rx = await _pair_with_drained_edge()
        try:
            waiting = asyncio.ensure_future(rx.poll(timeout=60_000))
            await asyncio.sleep(0.05)                 # the poll is registered with the loop
            raw_tx.send(b"reply")
            assert raw_rx.getsockopt(zmq.EVENTS) & zmq.POLLIN    # queued, and the edge drained
            with pytest.raises(asyncio.TimeoutError):
                await asyncio.wait_for(asyncio.shield(waiting), 2.0)
            waiting.cancel()
        finally:
            ctx.destroy(linger=0)

    asyncio.run(run())


def test_sliced_wait_returns_the_queued_message_after_one_slice():
    import zmq

    async def run():
        ctx, tx, rx, raw_tx, raw_rx = await _pair_with_drained_edge()
        try:
            get = nbexec.sliced_get_msg(_get_msg_of(rx), slice_s=0.2)
            waiting = asyncio.ensure_future(get(timeout=None))
            await asyncio.sleep(0.05)
            raw_tx.send(b"reply")
            assert raw_rx.getsockopt(zmq.EVENTS) & zmq.POLLIN
            msg = await asyncio.wait_for(waiting, 2.0)
            assert msg == {"frames": [b"reply"]}
        finally:
            ctx.destroy(linger=0)

    asyncio.run(run())


def test_sliced_wait_keeps_the_callers_deadline():
    calls: list[float] = []

    async def never(timeout=None):
        calls.append(timeout)
        await asyncio.sleep(timeout)
        raise Empty

    get = nbexec.sliced_get_msg(never, slice_s=0.05)
    with pytest.raises(Empty):
        asyncio.run(get(timeout=0.3))
    assert len(calls) >= 5                        # it kept asking until the deadline
    assert max(calls) <= 0.05 and min(calls) >= 0.0


def test_sliced_wait_passes_a_message_through_and_rejects_a_bad_slice():
    async def ready(timeout=None):
        return {"msg_type": "execute_reply", "timeout_seen": timeout}

    msg = asyncio.run(nbexec.sliced_get_msg(ready, slice_s=0.5)(timeout=30))
    assert msg == {"msg_type": "execute_reply", "timeout_seen": 0.5}
    with pytest.raises(ValueError, match="slice_s"):
        nbexec.sliced_get_msg(ready, slice_s=0)


@pytest.mark.slow
def test_execute_notebook_runs_a_widget_notebook_in_a_real_kernel(tmp_path):
    import nbformat
    from nbformat.v4 import new_code_cell, new_notebook

    nb = new_notebook(cells=[
        new_code_cell("import os; print(os.getcwd())"),
        new_code_cell("from ipywidgets import interact\n"
                      "ui = interact(lambda a: print('a =', a), a=(0, 10))"),
        new_code_cell("print(sum(range(5)))"),
    ])
    nbexec.execute_notebook(nb, tmp_path, cell_timeout=120)
    text = ["".join(o.get("text", "") for o in c.outputs if o.output_type == "stream")
            for c in nb.cells]
    assert text[0].strip() == str(tmp_path)            # the kernel ran in the folder given
    assert text[2].strip() == "10"
    assert any(o.output_type == "display_data" for o in nb.cells[1].outputs)
    nbformat.validate(nb)
