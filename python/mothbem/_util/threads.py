"""A thread pool that Ctrl-C cannot leave a worker of behind.

:class:`concurrent.futures.ThreadPoolExecutor` starts a worker inside ``submit``; a
KeyboardInterrupt that lands while ``Thread.start`` waits for the new thread to run leaves that
thread running but not recorded by the executor, so ``shutdown(wait=True)`` returns with it still
alive (seen on a loaded 2-core CI host: Ctrl-C right after a trim's first start got going). The
workers here carry a name unique to their pool, and shutting down with ``wait=True`` joins every
live thread of that name too. Such a worker ends by itself: it takes the executor's shutdown
sentinel from the queue like the others.
"""

from __future__ import annotations

import itertools
import threading
import time
from concurrent.futures import ThreadPoolExecutor

__all__ = ["WorkerPool"]

_POOLS = itertools.count()


class WorkerPool(ThreadPoolExecutor):
    """A :class:`~concurrent.futures.ThreadPoolExecutor` whose ``shutdown(wait=True)`` joins
    all of its workers, also one whose start an interrupt cut short.

    Parameters
    ----------
    max_workers : int
        The number of worker threads.
    name : str
        The workers' name prefix (``"{name}-{pool}_{worker}"``).
    """

    def __init__(self, max_workers: int, name: str) -> None:
        self.prefix = f"{name}-{next(_POOLS)}_"
        super().__init__(max_workers=max_workers, thread_name_prefix=self.prefix[:-1])

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        super().shutdown(wait=wait, cancel_futures=cancel_futures)
        if wait:
            self.join_all()

    def join_all(self) -> None:
        """Wait for every live thread of this pool (the executor has been shut down)."""
        me = threading.current_thread()
        for t in threading.enumerate():
            if t is me or not t.name.startswith(self.prefix):
                continue
            while True:
                try:
                    t.join()
                    break
                except RuntimeError:  # started, but not yet running: join cannot wait yet
                    time.sleep(0.001)
