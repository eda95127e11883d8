"""The multi-start driver of the trim search: starts, thread pool, budgets, interrupts.

Local solves run from a sequence of start points (the given kinematics first, then a seeded
scrambled Sobol or Latin hypercube sequence), several at once on a thread pool (the kernel
releases the GIL). Finished solves are counted in start order, and the zeros counted are those
of the first starts, so the answer does not depend on thread timing or the number of workers.
The search ends after ``n_zeros`` zeros, when a budget is spent, or on Ctrl-C (the results so
far are kept).
"""

from __future__ import annotations

import math
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from mothbem._util.threads import WorkerPool
from mothbem._util.validate import finite_scalar, positive_int
from mothbem.equilibrium.local import AnyEvent, LocalSettings, run_start
from mothbem.equilibrium.problem import Problem
from mothbem.equilibrium.result import TrimRun
from mothbem.exceptions import InputError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Budget:
    """When the search stops starting new local solves.

    Attributes
    ----------
    max_starts : int
        Local solves, the first included.
    max_evaluations : int or None
        Kernel evaluations.
    max_time : float or None
        Wall time from ``t_begin``, s.
    t_begin : float
        :func:`time.perf_counter` at the start of the search.
    """

    max_starts: int
    max_evaluations: int | None
    max_time: float | None
    t_begin: float

    @classmethod
    def check(cls, max_starts: Any, max_evaluations: Any, max_time: Any, t_begin: float) -> Budget:
        """A validated budget.

        Raises
        ------
        InputError
            ``max_starts`` or ``max_evaluations`` not an integer >= 1, ``max_time`` not > 0.
        """
        return cls(
            max_starts=positive_int("max_starts", max_starts),
            max_evaluations=None
            if max_evaluations is None
            else positive_int("max_evaluations", max_evaluations),
            max_time=None
            if max_time is None
            else finite_scalar("max_time", max_time, positive=True),
            t_begin=t_begin,
        )

    def as_record(self) -> dict[str, Any]:
        """The budget as provenance settings (``max_time_s`` in s)."""
        return {
            "max_starts": self.max_starts,
            "max_evaluations": self.max_evaluations,
            "max_time_s": self.max_time,
        }

    @property
    def deadline(self) -> float | None:
        """The :func:`time.perf_counter` time the search must end by."""
        return None if self.max_time is None else self.t_begin + self.max_time

    def spent(self, evaluations: int) -> str | None:
        """``"max_evaluations"`` or ``"max_time"`` if that budget is spent, else None."""
        if self.max_evaluations is not None and evaluations >= self.max_evaluations:
            return "max_evaluations"
        if self.max_time is not None and time.perf_counter() - self.t_begin >= self.max_time:
            return "max_time"
        return None


def start_points(kind: str, x_first: Array, seed: int | None, count: int) -> Array:
    """(count, k) normalised starts: ``x_first``, then ``count - 1`` of a seeded sequence.

    Raises
    ------
    InputError
        ``kind`` is neither ``"sobol"`` nor ``"lhs"``.
    """
    d = x_first.size
    n = count - 1
    if n <= 0:
        rest = np.zeros((0, d))
    elif kind == "sobol":
        m = max(0, math.ceil(math.log2(n)))
        rest = qmc.Sobol(d, scramble=True, rng=seed).random_base2(m)[:n]
    elif kind == "lhs":
        rest = qmc.LatinHypercube(d, rng=seed).random(n)
    else:
        raise InputError(f"sampler must be 'sobol' or 'lhs', got {kind!r}")
    return np.vstack([x_first[None], rest])


@dataclass(frozen=True)
class MultistartOutcome:
    """What the driver found.

    Attributes
    ----------
    runs : tuple of TrimRun
        The counted local solves (every one started, if interrupted), in start order.
    zero_runs : tuple of TrimRun
        The counted solves that ended at a zero (at most ``n_zeros`` unless interrupted).
    stop_reason : str
        As :attr:`mothbem.equilibrium.TrimResult.stop_reason`.
    """

    runs: tuple[TrimRun, ...]
    zero_runs: tuple[TrimRun, ...]
    stop_reason: str


def run_multistart(
    prob: Problem,
    X0: Array,
    local: LocalSettings,
    budget: Budget,
    *,
    tol: float,
    n_zeros: int,
    n_workers: int,
    progress: bool,
    label: str,
) -> MultistartOutcome:
    """Local solves from the rows of ``X0`` until ``n_zeros`` zeros, a budget, or Ctrl-C.

    Raises
    ------
    BaseException
        Whatever the user's callback raised (other than KeyboardInterrupt), after the workers
        have stopped.
    """
    # One start at a time on the main thread: its Jacobians may use the kernel's pool (in a
    # sweep's or Dask's worker thread, or beside other workers, the cores are taken already)
    prob.kernel_parallel = n_workers == 1 and threading.current_thread() is threading.main_thread()
    driver = _Driver(prob, X0, local, budget, tol=tol, n_zeros=n_zeros, n_workers=n_workers)
    driver.run(_progress_bar(progress, budget.max_starts, label))
    if prob.monitor.callback_error is not None:
        raise prob.monitor.callback_error
    return driver.outcome()


class _Driver:
    """The multi-start loop's state: runs finished, runs counted, zeros, what to start next."""

    def __init__(
        self,
        prob: Problem,
        X0: Array,
        local: LocalSettings,
        budget: Budget,
        *,
        tol: float,
        n_zeros: int,
        n_workers: int,
    ) -> None:
        self.prob = prob
        self.monitor = prob.monitor
        self.X0 = X0
        self.local = local
        self.budget = budget
        self.tol = tol
        self.n_zeros = n_zeros
        self.n_workers = n_workers
        self.runs: dict[int, TrimRun] = {}
        self.counted = 0  # runs 0..counted-1 are complete and counted
        self.zeros_idx: list[int] = []
        self.best_max = np.inf
        self.stop_reason = "max_starts"
        self.nxt = 0
        self.enough = False
        self.pending: dict[Future[TrimRun], tuple[int, threading.Event]] = {}
        self.bar: Any = None

    def job(self, i: int, ev: threading.Event) -> TrimRun:
        """Local solve ``i``, stopped by the search or by its own event."""
        return run_start(self.prob, i, self.X0[i], self.local, stop=AnyEvent(self.monitor.stop, ev))

    def may_start(self) -> bool:
        """Whether another start is wanted and allowed (sets the stop reason if not allowed)."""
        if self.enough or self.monitor.stop.is_set() or self.nxt >= self.budget.max_starts:
            return False
        reason = self.budget.spent(self.monitor.evaluations)
        if reason:
            self.stop_reason = reason
            return False
        return True

    def absorb(self) -> None:
        """Count finished runs in start order; on ``n_zeros`` zeros, cut the others short."""
        if self.enough:
            return
        while self.counted in self.runs:
            r = self.runs[self.counted]
            if r.is_zero(self.tol):
                self.zeros_idx.append(self.counted)
            self.best_max = min(self.best_max, float(np.max(np.abs(r.residuals))))
            self.counted += 1
            self.monitor.progress(self.counted, len(self.zeros_idx))
            if self.bar is not None:
                self.bar.set_postfix(
                    zeros=f"{len(self.zeros_idx)}/{self.n_zeros}",
                    best=f"{self.best_max:.2e}",
                    evals=self.monitor.evaluations,
                    refresh=False,
                )
                self.bar.update(1)
            if len(self.zeros_idx) >= self.n_zeros:
                self.enough = True
                self.stop_reason = "n_zeros"
                for _i, ev in self.pending.values():  # later starts are not needed
                    ev.set()
                return

    def serial(self) -> None:
        """One start at a time in the calling thread (where Ctrl-C lands)."""
        while True:
            if self.may_start():
                self.runs[self.nxt] = self.job(self.nxt, threading.Event())
                self.nxt += 1
            self.absorb()
            if (
                self.enough
                or self.monitor.stop.is_set()
                or self.nxt >= self.budget.max_starts
                or self.stop_reason != "max_starts"
            ):
                return

    def pooled(self, pool: WorkerPool) -> None:
        """Up to ``n_workers`` starts at once; the calling thread collects them."""
        while True:
            while len(self.pending) < self.n_workers and self.may_start():
                ev = threading.Event()
                self.pending[pool.submit(self.job, self.nxt, ev)] = (self.nxt, ev)
                self.nxt += 1
            if not self.pending:
                return
            done, _ = wait(list(self.pending), timeout=0.25, return_when=FIRST_COMPLETED)
            for f in done:
                i, _ev = self.pending.pop(f)
                self.runs[i] = f.result()
            self.absorb()

    def run(self, bar: Any) -> None:
        """Run the loop; on Ctrl-C or an error, stop the workers and keep what they found."""
        self.bar = bar
        pool = None
        if self.n_workers > 1:
            pool = WorkerPool(self.n_workers, "mothbem-trim")
        try:
            if pool is None:
                self.serial()
            else:
                self.pooled(pool)
        except KeyboardInterrupt:
            self.monitor.interrupted = True
        except BaseException:
            self.monitor.stop.set()
            raise
        finally:
            if self.monitor.interrupted:
                self.monitor.stop.set()
            if pool is not None:
                self._drain(pool)
            if bar is not None:
                bar.refresh()
                bar.close()

    def _drain(self, pool: WorkerPool) -> None:
        for f, (i, _ev) in list(self.pending.items()):
            try:
                self.runs[i] = f.result()
            except KeyboardInterrupt:
                self.monitor.interrupted = True
            except Exception:
                if not self.monitor.stop.is_set():
                    raise
        pool.shutdown(wait=True)

    def outcome(self) -> MultistartOutcome:
        """The counted runs and zeros (every run started, if interrupted)."""
        if self.monitor.interrupted:
            runs = [self.runs[i] for i in sorted(self.runs)]  # every run, cut short or not
            zeros = [r for r in runs if r.is_zero(self.tol)]
            return MultistartOutcome(tuple(runs), tuple(zeros), "interrupted")
        runs = [self.runs[i] for i in range(self.counted)]
        zeros = [self.runs[i] for i in self.zeros_idx[: self.n_zeros]]
        return MultistartOutcome(tuple(runs), tuple(zeros), self.stop_reason)


def _progress_bar(progress: bool, total: int, label: str) -> Any:
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(
        total=total,
        desc=f"trim ({label})",
        unit="start",
        disable=None,
        file=sys.stderr,
        leave=True,
    )


__all__ = ["Budget", "MultistartOutcome", "start_points", "run_multistart"]
