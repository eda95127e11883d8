"""Running a sweep's chunks on a Dask cluster (optional: ``pip install "mothbem[distributed]"``).

:func:`connect` checks a :class:`dask.distributed.Client` (or a scheduler address) before any
work; :func:`run_on_cluster` scatters the moth, the kinematics and the options to every worker
once, submits one task a chunk (:func:`mothbem.sweeps.chunks.run_chunk`) and yields the chunks
as they finish. Dask is imported only here, only when a client is used.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import Any

from mothbem.exceptions import InputError, MothbemError
from mothbem.sweeps import chunks
from mothbem.sweeps.grid import Columns

#: Seconds to wait for a scheduler to answer, or for a first worker to join.
TIMEOUT = 10.0

INSTALL = 'pip install "mothbem[distributed]"'


class ClusterError(MothbemError, ConnectionError):
    """The Dask client is closed, its scheduler cannot be reached, or it has no workers."""


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise InputError(f"sweeps on a cluster need dask.distributed: {INSTALL}") from None
    return distributed


def connect(client: Any, *, timeout: float | None = None) -> tuple[Any, bool]:
    """A running client with at least one worker, and whether it was made here.

    Parameters
    ----------
    client : dask.distributed.Client or str
        A client, or a scheduler address (``tcp://host:8786``): a client is made for it.
    timeout : float, optional
        Seconds to wait for the scheduler, and for a worker (default :data:`TIMEOUT`).

    Returns
    -------
    (Client, bool)
        The client, and True when it was made from an address (the caller closes it).

    Raises
    ------
    InputError
        dask.distributed is not installed (the message names the extra), or ``client`` is
        neither a Client nor an address.
    ClusterError
        The client is closed, the scheduler does not answer, or no worker joins in time.
    """
    distributed = _distributed()
    timeout = TIMEOUT if timeout is None else timeout
    made = False
    if isinstance(client, str):
        try:
            client = distributed.Client(client, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f"cannot reach the Dask scheduler at {client}: {exc}") from None
        made = True
    if not isinstance(client, distributed.Client):
        raise InputError(
            f"client must be a dask.distributed.Client or a scheduler address, got "
            f"{type(client).__name__}"
        )
    if client.status != "running":
        raise ClusterError(f"the Dask client is {client.status!r}, not running: make a new one")
    try:
        cores = client.ncores()
        if not cores:
            client.wait_for_workers(1, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        if made:
            client.close()
        raise ClusterError(f"the Dask cluster has no worker or does not answer: {exc}") from None
    return client, made


def run_on_cluster(
    client: Any, task: str, base: tuple[Any, Any, Any], todo: Sequence[tuple[int, Columns]]
) -> Generator[tuple[int, Columns], None, None]:
    """Run chunks on the cluster; yields ``(chunk index, outputs)`` as they finish.

    ``base`` (moth, kinematics, options) goes to every worker once (``client.scatter``). Closing
    the generator (an interrupt, an error) cancels the chunks not finished.

    Raises
    ------
    Exception
        Whatever a chunk raised (cases' own errors are rows, not raised).
    """
    distributed = _distributed()
    [shared] = client.scatter([base], broadcast=True, hash=False)  # a key of its own
    futures = {
        client.submit(chunks.run_chunk, task, shared, cols, pure=False): i for i, cols in todo
    }
    try:
        for fut in distributed.as_completed(futures):
            yield futures[fut], fut.result()
    finally:
        client.cancel(list(futures))


__all__ = ["INSTALL", "TIMEOUT", "ClusterError", "connect", "run_on_cluster"]
