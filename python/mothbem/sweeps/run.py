"""``sweep``: many cases of one moth and kinematics, evaluated, trimmed or analysed for their
stability, locally or on Dask.

Locally, evaluations run chunk after chunk in this process (each chunk one batch call a moth
and coefficient set, on the kernel's threads); trims and stability analyses run on a pool of
worker threads, one chunk a task (the kernel releases the GIL). With a ``dask.distributed``
client the chunks run on its cluster instead. Each finished chunk can be kept in a checkpoint
folder (:mod:`mothbem.sweeps.checkpoint`).

Every check comes before any work: the options' names and values, the cases, the output path,
the client (connected before the checkpoint folder is made), the checkpoint folder.

The result says how it went: ``attrs["provenance"]`` (also in a Parquet file's metadata) has
status ``"complete"`` only when every case is ``ok``, else ``"failed"`` (some case failed) or
``"not trimmed"`` (some trim found no zero), with the count of each status in its settings
(``cases_by_status``).

Ctrl-C: the chunks finished are kept (in the checkpoint when one is given; local trim threads
finish the chunk they are on first, and it is kept too; a second Ctrl-C stops those trims at
their next kernel call, and their chunks are not kept) and
:class:`SweepInterrupted` (a :class:`KeyboardInterrupt`) is raised, holding them as a DataFrame
in its ``frame`` (provenance status ``"interrupted"``); nothing is written to ``parquet``. Run
the same sweep again with the same checkpoint to go on.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import warnings
from collections.abc import Callable, Generator, Mapping, Sequence
from concurrent.futures import as_completed
from pathlib import Path
from typing import Any

import numpy as np

from mothbem._util.files import check_writable
from mothbem._util.optional import optional_import
from mothbem._util.plausibility import check_plausible
from mothbem._util.renamed import renamed
from mothbem._util.threads import WorkerPool
from mothbem._util.validate import path_arg, positive_int
from mothbem.exceptions import InputError, NotEquilibriumWarning, UndefinedPowerWarning
from mothbem.exceptions import SweepInterrupted as SweepInterrupted
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import Kinematics
from mothbem.model.evaluation import UNDEFINED_POWER
from mothbem.provenance import Provenance
from mothbem.sweeps import chunks
from mothbem.sweeps.cases import check_coefficients
from mothbem.sweeps.checkpoint import Checkpoint, atomic_write_parquet, describe, fingerprint
from mothbem.sweeps.grid import Columns, make_cases, n_cases, take
from mothbem.sweeps.stability import NOT_EQUILIBRIUM, trim_settings

#: Default cases a chunk: evaluations (one batch call a moth each), trims, and stability
#: analyses (about 15 ms a case) when not trimmed first (else as trims).
EVALUATE_CHUNK = 4096
TRIM_CHUNK = 8
STABILITY_CHUNK = 64


def _pandas() -> Any:
    return optional_import("pandas", "sweep (it returns a pandas DataFrame)")


def _workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class _Runner:
    """The chunks to run, yielded as ``(index, outputs)`` as they finish; :meth:`drain` (after
    an interrupt) yields the chunks that were running then, once they finish."""

    def __init__(self, gen: Generator[tuple[int, Columns], None, None]) -> None:
        self.gen = gen

    def __iter__(self) -> Generator[tuple[int, Columns], None, None]:
        return self.gen

    def drain(self) -> Generator[tuple[int, Columns], None, None]:
        """Nothing is running in the background of a local loop or a cluster (cancelled)."""
        yield from ()

    def halt(self) -> None:
        """Stop what is still running (a second Ctrl-C); nothing runs in the background here."""

    def close(self) -> None:
        """Stop: cancel what has not started."""
        self.gen.close()


def _local(task: str, base: Any, todo: Sequence[tuple[int, Columns]]) -> _Runner:
    return _Runner(((i, chunks.run_chunk(task, base, cols)) for i, cols in todo))


class _Pool(_Runner):
    """Trims (or stability analyses) on a pool of worker threads, one chunk a task: a trim
    spends most of its time in the kernel, which releases the GIL (and a thread pool needs no
    ``if __name__ == "__main__"`` guard, unlike spawned processes). Ctrl-C reaches only the
    main thread: the chunks running in the threads finish, and :meth:`drain` yields them."""

    def __init__(
        self, task: str, base: Any, todo: Sequence[tuple[int, Columns]], n_workers: int
    ) -> None:
        self.pool = WorkerPool(n_workers, "mothbem-sweep")
        self.halted = threading.Event()  # set: the running trims stop at their next kernel call
        self.futures = {
            self.pool.submit(chunks.run_chunk, task, base, c, self.halted): i for i, c in todo
        }
        super().__init__(self._finished())

    def _finished(self) -> Generator[tuple[int, Columns], None, None]:
        for fut in as_completed(self.futures):
            yield self.futures[fut], fut.result()

    def drain(self) -> Generator[tuple[int, Columns], None, None]:
        """Cancel the chunks not started; yield those running as they finish (a chunk that
        raised is left out: the interrupt is what is reported)."""
        self.pool.shutdown(wait=False, cancel_futures=True)
        running = [f for f in self.futures if not f.cancelled()]
        for fut in as_completed(running):
            if fut.exception() is None:
                yield self.futures[fut], fut.result()

    def halt(self) -> None:
        """Stop the running trims too (their chunks are not kept), and cancel the rest."""
        self.halted.set()
        self.pool.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        """Cancel the chunks not started (the threads end with the chunk they are on)."""
        super().close()
        self.pool.shutdown(wait=False, cancel_futures=True)


def _progress(total: int, enabled: bool) -> Any:
    from tqdm.auto import tqdm

    return tqdm(
        total=total, unit="case", desc="sweep", disable=not (enabled and sys.stderr.isatty())
    )


def _chunk_size(
    task: str, size: int, chunk_size: Any, n_workers: int, opts: Mapping[str, Any]
) -> int:
    if chunk_size is not None:
        return positive_int("chunk_size", chunk_size)
    if task == "evaluate":
        return EVALUATE_CHUNK
    most = STABILITY_CHUNK if task == "stability" and opts.get("trim") is None else TRIM_CHUNK
    return max(1, min(most, math.ceil(size / (4 * n_workers))))


def _with_record(
    task: str, kinematics: Any, task_options: Mapping[str, Any]
) -> tuple[Any, dict[str, Any]]:
    """The kinematics of a :class:`~mothbem.model.record.KinematicsRecord` and the task's
    options with what the record carries where not given (a trim's also its bounds, its
    ``k_L``/``k_D`` as start values; a stability sweep's trim first its bounds too)."""
    from mothbem.equilibrium.search import trim_keywords
    from mothbem.model.record import KinematicsRecord, merge_keywords

    if task == "trim":
        kin, out, _ = merge_keywords(kinematics, task_options, trim_keywords(), bounds="bounds")
        return kin, out
    bounds = kinematics.bounds if isinstance(kinematics, KinematicsRecord) else None
    kin, out, _ = merge_keywords(kinematics, task_options)
    if task == "stability" and bounds:
        first = trim_settings(out.get("trim"))
        if first is not None and first.get("bounds") is None:
            out["trim"] = {**first, "bounds": bounds}
    return kin, out


def _check_base(moth: Any, kin: Any) -> None:
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    if not isinstance(kin, Kinematics):
        raise InputError(f"kinematics must be a mothbem.Kinematics, got {type(kin).__name__}")


def _check_cases(cols: Columns, opts: Mapping[str, Any]) -> None:
    if "swap" in cols and any(cols["swap"]) and opts.get("donor") is None:
        raise InputError("vary swaps parts: give donor=(moth, kinematics)")
    check_coefficients(opts.get("aerodynamics"), cols)
    if "speed" in cols:
        if opts.get("condition") not in (None, "recorded"):
            raise InputError(
                f"condition={opts['condition']!r} and vary['speed'] both set the forward speed: "
                "give one (the cases' speeds, with condition='recorded' or none)"
            )
        speeds = np.asarray(cols["speed"], dtype=float)
        for v in dict.fromkeys((float(speeds.min()), float(speeds.max()))):
            check_plausible("flight speed", v, "sweep vary['speed']", stacklevel=5)


def _frame(pd: Any, parts: Mapping[int, Any], columns: Sequence[str]) -> Any:
    if not parts:
        return pd.DataFrame(columns=list(columns))
    frame = pd.concat([parts[i] for i in sorted(parts)], ignore_index=True)
    return frame


def status_of(frame: Any, interrupted: bool = False) -> tuple[str, dict[str, int]]:
    """A sweep's :data:`mothbem.provenance.STATUSES` value and its cases by status.

    ``"interrupted"`` when it was; else ``"failed"`` when a case failed, ``"not trimmed"`` when
    a trim found no zero, ``"complete"`` when every case is ``ok``.
    """
    counts = {s: int((frame["status"] == s).sum()) for s in chunks.STATUSES}
    if interrupted:
        return "interrupted", counts
    for status in ("failed", "not trimmed"):
        if counts[status]:
            return status, counts
    return "complete", counts


def provenance_of(
    moth: Moth,
    kin: Kinematics,
    cols: Columns,
    task: str,
    opts: Mapping[str, Any],
    frame: Any,
    interrupted: bool = False,
) -> Provenance:
    """The provenance of a sweep (its settings; no input files), its status from ``frame``'s
    (:func:`status_of`)."""
    status, counts = status_of(frame, interrupted)
    return Provenance(
        settings={
            "sweep_task": task,
            "moth": moth.name,
            "kinematics": kin.name,
            "vary": sorted(cols),
            "n_cases": n_cases(cols),
            "cases_by_status": counts,
            "options": describe(dict(opts)),
        },
        status=status,
    )


def _warn_undefined_power(frame: Any) -> None:
    """One warning for the cases whose power is undefined (their messages say so)."""
    n = int(frame["message"].str.contains(chunks.POWER_UNDEFINED, regex=False).sum())
    if n:
        warnings.warn(
            f"sweep: {n} of {len(frame)} case(s): {UNDEFINED_POWER}; their P_total_W and "
            "P_total_per_kg are NaN (their message says so). Forces, moments and residuals "
            "are unaffected.",
            UndefinedPowerWarning,
            stacklevel=3,
        )


def _warn_not_equilibrium(frame: Any) -> None:
    """One warning for the points a stability sweep analysed as given that are not equilibria
    (their messages say so; a trim that found no zero has its own status)."""
    if "equilibrium" not in frame:
        return
    n = int((~frame["equilibrium"].astype(bool) & (frame["status"] == "ok")).sum())
    if n:
        warnings.warn(
            f"sweep: {n} of {len(frame)} case(s) are {NOT_EQUILIBRIUM} (their equilibrium "
            "column is False, their message gives the residuals): the linearisation is still "
            "defined but the moth accelerates there; trim first with trim=True",
            NotEquilibriumWarning,
            stacklevel=4,  # the caller of sweep (through its renaming wrapper)
        )


def _connect(client: Any) -> tuple[Any, bool]:
    if client is None:
        return None, False
    from mothbem.sweeps.distributed import connect

    return connect(client)


def _check_paths(checkpoint: Any, parquet: Any) -> tuple[Path | None, Path | None]:
    """The checkpoint folder and Parquet file as paths, the file writable and pyarrow there to
    write it, before any work.

    Raises
    ------
    InputError
        Not a path, or a Parquet file that cannot be written.
    MissingDependencyError
        A Parquet file without pyarrow.
    """
    ckpt = None if checkpoint is None else path_arg("checkpoint", checkpoint)
    out = None if parquet is None else path_arg("parquet", parquet)
    if out is not None:
        optional_import("pyarrow.parquet", "Parquet files")
        check_writable(out)
    return ckpt, out


@renamed(n_jobs="n_workers")
def sweep(
    moth: Moth,
    kinematics: Kinematics,
    vary: Any,
    *,
    task: str = "evaluate",
    client: Any = None,
    checkpoint: str | os.PathLike[str] | None = None,
    chunk_size: int | None = None,
    progress: bool = True,
    parquet: str | os.PathLike[str] | None = None,
    n_workers: int | None = None,
    **task_options: Any,
) -> Any:
    """Evaluate, trim or analyse the stability of many cases of a moth and kinematics, locally
    or on a Dask cluster.

    Parameters
    ----------
    moth : Moth
        The base moth.
    kinematics : Kinematics or KinematicsRecord
        The base kinematics; a record also brings what it carries where ``task_options`` does
        not (:func:`mothbem.evaluate`; a trim's also its bounds).
    vary : mapping of str to sequence, or pandas.DataFrame
        Parameter name to values, taken as a full grid (the first name varies slowest), or one
        case a row. Names: the fourteen trim unknowns (``n``, ``beta_r``, ``chi_mean``, ...,
        ``theta_pp``, ``k_L``, ``k_D``; Hz, rad), ``speed`` (the forward flight speed, m/s: the
        mean of ``u``, as :meth:`mothbem.Kinematics.with_forward_speed`), ``wing_scale``
        (isometric: lengths times s, area times s^2), ``mass`` (total, kg; wing mass kept),
        ``swap`` (tuples of :data:`mothbem.configurations.PARTS` from ``donor``) and the
        aerodynamic coefficients
        (:data:`mothbem.sweeps.grid.COEFFICIENTS`: ``C_L.sin_cos``, ``C_D.sin3``, ``C_R``,
        ``added_mass.translational``, ``rotational_drag``, ...; set on ``aerodynamics``). See
        :mod:`mothbem.sweeps.cases` for the order they are applied in.
    task : {"evaluate", "trim", "stability"}
        :func:`mothbem.evaluate` (batched), :func:`mothbem.trim` or :func:`mothbem.stability`
        (trimmed first with ``trim=``) each case.
    client : dask.distributed.Client or str, optional
        Run the chunks on this cluster (or the scheduler at this address).
    checkpoint : path-like, optional
        Folder keeping each finished chunk: the same sweep run again recomputes only what is
        missing.
    chunk_size : int, optional
        Cases a chunk (default 4096 evaluations; trims: up to 8, stability analyses up to 64,
        so every worker gets work).
        Needed for more than :data:`mothbem.sweeps.grid.MAX_CASES` cases.
    progress : bool
        A progress bar on stderr (when it is a terminal).
    parquet : path-like, optional
        Also write the table there as Parquet (atomically; provenance, with the status, in its
        metadata). Not written when the sweep is interrupted.
    n_workers : int, optional
        Threads of local trims and stability analyses, a chunk each (default the cores;
        ``n_jobs=`` before 0.2).
    **task_options
        ``donor=(moth, kinematics)`` for swaps; ``aerodynamics`` (a :class:`mothbem.Aerodynamics`,
        default the SI's Manduca set) for both tasks; for evaluations ``k_L``, ``k_D``,
        ``n_samples``, ``options`` (a :class:`mothbem.ModelOptions`), ``constants``, ``rho``;
        for trims :func:`mothbem.trim`'s keywords (``k_L``/``k_D`` are its start values;
        ``options`` the model switches, ``solver`` the solver settings); for stability
        :func:`mothbem.stability`'s (``k_L``, ``k_D``, ``aerodynamics``, ``options``,
        ``constants``, ``n_samples``, ``body_drag``, ``inertial``, ``condition``, ``tol``) and
        ``trim`` (True, or a mapping of :func:`mothbem.trim`'s search settings such as
        ``n_zeros``, ``bounds``, ``fixed``: each case is trimmed first with the same model,
        its ``k_L``/``k_D`` the start values, and the trim's best point analysed).

    Returns
    -------
    pandas.DataFrame
        One row a case: the inputs, then :func:`mothbem.sweeps.chunks.output_columns`
        (``status`` is ``"ok"``, ``"failed"`` or ``"not trimmed"``; ``message`` says why, and
        says when a case's power is undefined, NaN, or a point analysed is not an
        equilibrium). ``attrs["provenance"]`` holds the provenance: status ``"complete"`` only
        when every case is ok (:func:`status_of`). A stability sweep's columns are fixed
        (eight mode groups, mode 1 the least stable, a documented fill past ``n_modes``:
        :mod:`mothbem.sweeps.stability`).

    Raises
    ------
    InputError
        Before any work: an unknown name (the known ones listed), an empty grid, a varied
        ``speed`` with a ``condition`` that sets another, more than
        ``MAX_CASES`` cases without ``chunk_size``, an unknown option or a bad value of one
        (named), a malformed client address, a checkpoint folder of another sweep (naming what
        differs), an output that cannot be written.
    MissingDependencyError
        pandas, pyarrow or dask.distributed missing (with its ``pip install`` line).
    ClusterError
        The client is closed or its cluster unreachable (before any work or checkpoint).
    SweepInterrupted
        On Ctrl-C, after keeping the finished chunks (a KeyboardInterrupt).

    Warns
    -----
    UndefinedPowerWarning
        Once, when some cases' power is undefined (how many).
    PlausibilityWarning
        Before any work, for a varied ``speed`` outside 0-10 m/s.
    NotEquilibriumWarning
        Once, when some points a stability sweep analysed are not equilibria (how many).
    """
    kinematics, task_options = _with_record(task, kinematics, task_options)
    _check_base(moth, kinematics)
    opts = chunks.check_options(task, task_options, moth, kinematics)
    cols = make_cases(vary, chunk_size=chunk_size)
    _check_cases(cols, opts)
    pd = _pandas()
    n_workers = _workers() if n_workers is None else positive_int("n_workers", n_workers)
    checkpoint, parquet = _check_paths(checkpoint, parquet)
    csize, slices = _slices(task, n_cases(cols), chunk_size, n_workers, opts, checkpoint)

    def prov(frame: Any, interrupted: bool = False) -> Provenance:
        return provenance_of(moth, kinematics, cols, task, opts, frame, interrupted)

    client, made = _connect(client)  # before the checkpoint: a bad client writes nothing
    try:
        ckpt = None
        if checkpoint is not None:
            fp = fingerprint(moth, kinematics, cols, task, opts, csize)
            ckpt = Checkpoint(checkpoint, fp, len(slices), opts)
        parts = _execute(
            pd, task, (moth, kinematics, opts), cols, slices, ckpt, client, n_workers, progress
        )
    except SweepInterrupted as exc:
        exc.frame.attrs["provenance"] = prov(exc.frame, interrupted=True).as_dict()
        raise
    finally:
        if made:
            client.close()
    frame = _frame(pd, parts, [*cols, *chunks.output_columns(task)])
    return _finish_table(frame, prov(frame), parquet)


def _slices(
    task: str,
    size: int,
    chunk_size: int | None,
    n_workers: int,
    opts: Mapping[str, Any],
    checkpoint: Path | None,
) -> tuple[int, list[slice]]:
    """The chunk size and the chunks' slices of the ``size`` cases (a resumed sweep keeps the
    chunks its checkpoint has)."""
    csize = _chunk_size(task, size, chunk_size, n_workers, opts)
    if chunk_size is None and checkpoint is not None:
        csize = Checkpoint.stored_chunk_size(checkpoint) or csize
    return csize, [slice(a, min(a + csize, size)) for a in range(0, size, csize)]


def _finish_table(frame: Any, record: Provenance, parquet: Path | None) -> Any:
    """The finished table: its provenance attached, the once-a-sweep warnings, the Parquet."""
    frame.attrs["provenance"] = record.as_dict()
    _warn_undefined_power(frame)
    _warn_not_equilibrium(frame)
    if parquet is not None:
        atomic_write_parquet(frame, Path(parquet), record)
    return frame


def _runner(
    task: str,
    base: Any,
    todo: Sequence[tuple[int, Columns]],
    client: Any,
    n_workers: int,
) -> _Runner:
    if client is not None:
        from mothbem.sweeps.distributed import run_on_cluster

        return _Runner(run_on_cluster(client, task, base, todo))
    if task in ("trim", "stability") and n_workers > 1 and len(todo) > 1:
        return _Pool(task, base, todo, min(n_workers, len(todo)))
    return _local(task, base, todo)


def _drain(runner: _Runner, parts: Mapping[int, Any], keep: Callable[[int, Columns], None]) -> None:
    """Keep the chunks that were running at an interrupt, as they finish (a second Ctrl-C
    stops them, and they are not kept)."""
    try:
        for i, out in runner.drain():
            if i not in parts:
                keep(i, out)
    except KeyboardInterrupt:
        runner.halt()


def _execute(
    pd: Any,
    task: str,
    base: tuple[Moth, Kinematics, dict[str, Any]],
    cols: Columns,
    slices: list[slice],
    ckpt: Checkpoint | None,
    client: Any,
    n_workers: int,
    progress: bool,
) -> dict[int, Any]:
    """Run the chunks not in the checkpoint; returns every chunk's frame by index."""
    parts: dict[int, Any] = {}
    if ckpt is not None:
        for i in ckpt.done():
            parts[i] = ckpt.load(i)
    todo = [(i, take(cols, sl)) for i, sl in enumerate(slices) if i not in parts]
    bar = _progress(n_cases(cols), progress)
    bar.update(sum(len(p) for p in parts.values()))

    def keep(i: int, out: Columns) -> None:
        part = pd.DataFrame({**take(cols, slices[i]), **out})
        if ckpt is not None:
            ckpt.save(i, part)
        parts[i] = part
        bar.update(len(part))

    runner = _runner(task, base, todo, client, n_workers)
    with warnings.catch_warnings():  # in the rows' messages, and warned once at the end
        warnings.simplefilter("ignore", UndefinedPowerWarning)
        try:
            for i, out in runner:
                keep(i, out)
        except KeyboardInterrupt:
            _drain(runner, parts, keep)
            frame = _frame(pd, parts, [*cols, *chunks.output_columns(task)])
            raise SweepInterrupted(
                frame, None if ckpt is None else ckpt.folder, len(parts), len(slices)
            ) from None
        finally:
            runner.close()
            bar.close()
    return parts


__all__ = [
    "EVALUATE_CHUNK",
    "STABILITY_CHUNK",
    "TRIM_CHUNK",
    "SweepInterrupted",
    "provenance_of",
    "status_of",
    "sweep",
]
