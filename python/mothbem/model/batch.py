"""Many wingstrokes of one moth in one kernel call: :func:`evaluate_batch`, the means of each
item computed in parallel (GIL released), the trim search's and the sweeps' fast path."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem import _core
from mothbem._util.validate import finite_array
from mothbem.conventions.constants import DEFAULT_N_SAMPLES, Constants
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth, Wing
from mothbem.kinematics.series import Kinematics, SampledKinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.kernel import (
    MAX_BATCH,
    MAX_BATCH_SAMPLES,
    as_moth,
    at_most,
    checked_n_samples,
    fourier_batch,
    kernel_model,
    power_flag,
    warn_undefined_power,
)
from mothbem.model.options import ModelOptions
from mothbem.model.overflow import largest_coefficient, largest_state, named_overflow
from mothbem.model.record import KinematicsRecord
from mothbem.model.results import BatchMeans, residuals


def _largest_item_input(items: Any, i: int | None) -> str:
    """The largest input of batch item ``i`` (of all items when None), named."""
    if len(items) == 1:
        sampled = items[0] if i is None else [items[0][i]]
        return max((largest_state(k.states) for k in sampled), key=len)
    table, n_arr, _ = items
    if i is None:
        i = int(np.argmax(np.abs(table).reshape(len(table), -1).max(axis=1)))
    return largest_coefficient(table[i], float(n_arr[i]))


def _broadcast(
    name: str, value: float | ArrayLike, size: int, *, positive: bool = False
) -> np.ndarray:
    """``value`` as one entry per batch item (``positive``: each > 0, as trim factors are)."""
    arr = finite_array(name, value, positive=positive)
    if arr.ndim == 0:
        return np.full(size, float(arr))
    if arr.shape != (size,):
        raise InputError(
            f"{name} has shape {arr.shape}; expected a scalar or ({size},) like the batch"
        )
    return np.ascontiguousarray(arr)


def _batch_records(kinematics: Any, given: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """A batch's kinematics with its :class:`KinematicsRecord` items unwrapped, and the model
    arguments: per item the records' ``k_L``/``k_D`` where the caller gave none; the records'
    coefficient set, options, constants and samples where the caller gave none, which must
    then be the same in every record.

    Raises
    ------
    InputError
        Two records that carry different values of an argument the caller did not give.
    """
    if kinematics is None or isinstance(kinematics, (str, bytes)):
        return kinematics, given
    if not isinstance(kinematics, Iterable):
        raise InputError(
            "kinematics must be a sequence of Kinematics, KinematicsRecord or SampledKinematics, "
            f"got {type(kinematics).__name__}"
        )
    items = list(kinematics)
    if not any(isinstance(k, KinematicsRecord) for k in items):
        return items, given
    out = dict(given)
    records = [(i, k) for i, k in enumerate(items) if isinstance(k, KinematicsRecord)]
    for key in ("aerodynamics", "options", "constants", "n_samples"):
        if out[key] is not None:
            continue
        values = {i: r.model[key] for i, r in records if key in r.model}
        first = next(iter(values.items()), None)
        for i, v in values.items():
            if first is not None and v != first[1]:
                raise InputError(
                    f"kinematics[{i}] and kinematics[{first[0]}] are records with different "
                    f"{key}: give {key}= to use one for the whole batch"
                )
        if first is not None:
            out[key] = first[1]
    for key in ("k_L", "k_D"):
        if out[key] is None and any(r.model.get(key) is not None for _, r in records):
            out[key] = [
                (k.model.get(key, 1.0) if isinstance(k, KinematicsRecord) else 1.0) for k in items
            ]
    plain = [k.kinematics if isinstance(k, KinematicsRecord) else k for k in items]
    return plain, out


def evaluate_batch(
    moth: Moth | Wing,
    kinematics: Sequence[Kinematics | KinematicsRecord] | Sequence[SampledKinematics] | None = None,
    k_L: float | ArrayLike | None = None,
    k_D: float | ArrayLike | None = None,
    *,
    coeffs: ArrayLike | None = None,
    n: ArrayLike | None = None,
    beta_r: ArrayLike | None = None,
    n_samples: int | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
    with_power: bool | None = None,
    aerodynamics: Aerodynamics | None = None,
    hinge: tuple[float, float] | None = None,
) -> BatchMeans:
    """Wingstroke means for many parameter sets of one moth, in parallel.

    Give either a sequence of :class:`Kinematics` or of :class:`SampledKinematics` (each item
    its own samples, of any harmonic content: measured traces, CFD kinematics; all items of one
    kind), or the raw arrays ``coeffs`` (B, 7, 7), ``n`` (B,) and ``beta_r`` (B,) (the trim's
    path, which avoids building objects). The flight condition is part of each kinematics (its
    ``u`` and ``w``).

    Parameters
    ----------
    moth : Moth or Wing
        As for :func:`evaluate` (a Wing alone: forces and moments only).
    kinematics : sequence of Kinematics, KinematicsRecord or SampledKinematics, optional
        The items. Records (:func:`mothbem.read_kinematics`) bring their trim factors, and
        their coefficient set, options, constants and samples (the same in every record),
        wherever the argument is not given.
    k_L : float or array_like (B,), optional
        Trim factor on lift, one per item or one for all; default 1 (or the records').
    k_D : float or array_like (B,), optional
        Trim factor on drag, one per item or one for all; default 1 (or the records').
    n_samples : int, optional
        Samples per wingstroke of Fourier kinematics (sampled kinematics keep their own);
        default :data:`DEFAULT_N_SAMPLES` (or the records').
    coeffs : array_like (B, 7, 7), optional
        Fourier coefficients of each item (:meth:`Kinematics.as_array`).
    n : array_like (B,), optional
        Wingbeat frequency of each item, Hz.
    beta_r : array_like (B,), optional
        Stroke-plane roll of each item, rad.
    options : ModelOptions, optional
        Model switches, as for :func:`evaluate`.
    constants : Constants, optional
        Physical constants, as for :func:`evaluate`.
    rho : float, optional
        Air density, kg m^-3, as for :func:`evaluate`.
    with_power : bool, optional
        Also compute the powers (the profile loop adds about 15 % to the time); default True
        for a Moth, False for a Wing.
    aerodynamics : Aerodynamics, optional
        The coefficient set (docs/model.md section 4.8); default the SI's Manduca set.
    hinge : (float, float), optional
        For a Wing alone, as for :func:`evaluate`.

    Returns
    -------
    BatchMeans
        For a Wing alone, ``residuals``, ``inertial_force_mean`` and ``body_drag_mean`` are NaN.

    Raises
    ------
    InputError
        If an argument is invalid, or a size is above its limit: more than ``MAX_BATCH`` items,
        ``n_samples`` above ``MAX_SAMPLES``, more than ``MAX_STRIPS`` strips, or sampled
        kinematics of more than ``MAX_BATCH_SAMPLES`` samples in all; or a batch mixing
        Kinematics and SampledKinematics.
    ModelOverflowError
        Inputs so large that the model's arithmetic overflows (an InputError; names the
        series).
    InternalError
        On an internal error of the kernel (a bug: please report it; a RuntimeError).
    """
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    given: dict[str, Any] = {"k_L": k_L, "k_D": k_D, "n_samples": n_samples, "options": options}
    given.update(constants=constants, aerodynamics=aerodynamics)
    kinematics, m = _batch_records(kinematics, given)
    k_L = 1.0 if m["k_L"] is None else m["k_L"]
    k_D = 1.0 if m["k_D"] is None else m["k_D"]
    aerodynamics = m["aerodynamics"]
    moth, has_body = as_moth(moth, hinge)
    with_power = power_flag(with_power, has_body)
    c, model = kernel_model(moth, m["constants"], rho, m["options"], aerodynamics)
    n_samples = checked_n_samples(DEFAULT_N_SAMPLES if m["n_samples"] is None else m["n_samples"])
    items = _batch_items(kinematics, coeffs, n, beta_r)
    size = len(items[0]) if isinstance(items[0], list) else items[0].shape[0]
    kl = _broadcast("k_L", k_L, size, positive=True)
    kd = _broadcast("k_D", k_D, size, positive=True)
    with named_overflow(lambda i: _largest_item_input(items, i), moth):
        raw = _run_batch(model, items, kl, kd, n_samples, with_power)
    power: dict[str, NDArray[np.float64]] | None = None
    if with_power:
        warn_undefined_power(raw["induced_defined"], "evaluate_batch")
        power = {k: raw[k] for k in ("profile", "induced", "parasite", "total")}
        power["mean_abs_inertial"] = raw["mean_abs_inertial_power"]
    weight = moth.body.mass * c.g if has_body else np.nan

    def body_only(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return x if has_body else np.full_like(x, np.nan)

    return BatchMeans(
        force_mean=raw["force_mean"],
        moment_mean=raw["moment_mean"],
        residuals=residuals(raw["force_mean"], raw["moment_mean"], weight, moth.wing.r2),
        inertial_force_mean=body_only(raw["inertial_force_mean"]),
        body_drag_mean=body_only(raw["body_drag_mean"]),
        power=power,
    )


_BatchItems = (
    tuple[list[SampledKinematics]]
    | tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
)


def _batch_items(
    kinematics: Sequence[Kinematics | SampledKinematics] | None,
    coeffs: ArrayLike | None,
    n: ArrayLike | None,
    beta_r: ArrayLike | None,
) -> _BatchItems:
    """A batch's items: ``(sampled,)`` for sampled states, or ``(table, n, beta_r)`` arrays
    for Fourier kinematics (given as objects or as arrays)."""
    if kinematics is not None:
        if coeffs is not None or n is not None or beta_r is not None:
            raise InputError("give either kinematics or coeffs/n/beta_r, not both")
        if isinstance(kinematics, (str, bytes)):
            raise InputError("kinematics must be a sequence of mothbem.Kinematics, got a str")
        if not isinstance(kinematics, Iterable):
            raise InputError(
                f"kinematics must be a sequence of mothbem.Kinematics, got "
                f"{type(kinematics).__name__}"
            )
        kin = list(kinematics)
        if not kin:
            raise InputError("kinematics is an empty batch")
        at_most("len(kinematics)", len(kin), MAX_BATCH, " (the batch size)")
        kind = SampledKinematics if isinstance(kin[0], SampledKinematics) else Kinematics
        for i, k in enumerate(kin):
            if not isinstance(k, kind):
                raise InputError(
                    f"kinematics[{i}] must be a mothbem.{kind.__name__} like kinematics[0] (a "
                    f"batch is all Kinematics or all SampledKinematics), got {type(k).__name__}"
                )
        if kind is SampledKinematics:
            return ([k for k in kin if isinstance(k, SampledKinematics)],)
        fourier = [k for k in kin if isinstance(k, Kinematics)]
        return (
            np.stack([k.as_array() for k in fourier]),
            np.array([k.n for k in fourier]),
            np.array([k.beta_r for k in fourier]),
        )
    if coeffs is None or n is None or beta_r is None:
        raise InputError("give kinematics, or all of coeffs, n and beta_r")
    table = finite_array("coeffs", coeffs, shape=(None, 7, 7))
    if table.shape[0] == 0:
        raise InputError("coeffs is an empty batch")
    at_most("len(coeffs)", table.shape[0], MAX_BATCH, " (the batch size)")
    n_arr = _broadcast("n", n, table.shape[0])
    if not (n_arr > 0).all():
        i = int(np.argmin(n_arr > 0))
        raise InputError(f"n must be > 0; entry {i} is {float(n_arr[i])!r}")
    return table, n_arr, _broadcast("beta_r", beta_r, table.shape[0])


def _run_batch(
    model: Any,
    items: _BatchItems,
    kl: NDArray[np.float64],
    kd: NDArray[np.float64],
    n_samples: int,
    with_power: bool,
) -> Any:
    """The kernel's batch call for sampled states or for Fourier kinematics."""
    if len(items) == 1:
        sampled = items[0]
        states = [np.ascontiguousarray(k.states, dtype=np.float64) for k in sampled]
        total = sum(s.shape[-1] for s in states)
        at_most("the samples of kinematics", total, MAX_BATCH_SAMPLES, " (all items together)")
        return _core.evaluate_batch_states(
            model,
            states,
            np.array([k.period for k in sampled], dtype=np.float64),
            np.array([k.beta_r for k in sampled], dtype=np.float64),
            kl,
            kd,
            with_power,
        )
    table, n_arr, br_arr = items
    return fourier_batch(model, table, n_arr, br_arr, kl, kd, n_samples, with_power)


__all__ = ["evaluate_batch"]
