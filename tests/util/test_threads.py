"""The pool that a Ctrl-C during a worker's start cannot leave a thread of behind.

The interrupt is made to land where it did on CI: inside ``Thread.start``, after the new thread
is running but before the executor has recorded it. A plain ThreadPoolExecutor (the control)
then returns from ``shutdown(wait=True)`` with that thread alive; :class:`WorkerPool` does not.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from mothbem._util.threads import WorkerPool


def _interrupt_second_start(monkeypatch: pytest.MonkeyPatch) -> list[threading.Thread]:
    started: list[threading.Thread] = []
    real = threading.Thread.start

    def start(self: threading.Thread) -> None:
        real(self)
        started.append(self)
        if len(started) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(threading.Thread, "start", start)
    return started


def _submit_two(pool: ThreadPoolExecutor, gate: threading.Event) -> None:
    pool.submit(gate.wait)  # keeps the first worker busy, so the second submit starts another
    with pytest.raises(KeyboardInterrupt):
        pool.submit(gate.wait)


def test_a_plain_executor_leaves_the_interrupted_worker_running(monkeypatch):
    started = _interrupt_second_start(monkeypatch)
    gate = threading.Event()
    pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="plain")
    _submit_two(pool, gate)
    monkeypatch.undo()
    stray = started[1]
    try:
        pool.shutdown(wait=False)
        assert stray not in pool._threads  # what makes the race: the executor never saw it
    finally:
        gate.set()
        stray.join(timeout=10)


def test_worker_pool_joins_the_interrupted_worker(monkeypatch):
    started = _interrupt_second_start(monkeypatch)
    gate = threading.Event()
    pool = WorkerPool(2, "mothbem-test")
    _submit_two(pool, gate)
    monkeypatch.undo()
    gate.set()
    pool.shutdown(wait=True)
    assert len(started) == 2
    assert not any(t.is_alive() for t in started)
    assert not [t for t in threading.enumerate() if t.name.startswith(pool.prefix)]


def test_worker_names_are_unique_to_each_pool():
    a, b = WorkerPool(1, "mothbem-test"), WorkerPool(1, "mothbem-test")
    try:
        assert a.prefix != b.prefix
        assert a.submit(lambda: threading.current_thread().name).result().startswith(a.prefix)
    finally:
        a.shutdown()
        b.shutdown()
