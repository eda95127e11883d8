"""The calibration's design: each record's term forces and data on the kinematics' samples,
weighted and stacked into one least-squares problem (docs/tutorials/calibration.md).

The model's force is linear in most of its coefficients: ``F(t) = sum_k c_k B_k(t)`` with
``B_k`` the force of term ``k`` at unit coefficient (:func:`mothbem.term_forces`). Each record
contributes, per fitted component (Fx, Fz, My by default), one row per sample (the time course)
and one row for the wingstroke mean, weighted as :func:`weights_of` describes.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem.exceptions import CollinearTermsWarning as CollinearTermsWarning
from mothbem.exceptions import InputError
from mothbem.exceptions import MeansNotExactWarning as MeansNotExactWarning

Array = NDArray[np.float64]

#: The six components of a force-and-moment record, body frame.
COMPONENTS: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: The components fitted by default (the others vanish for two mirrored wings).
SAGITTAL: tuple[str, ...] = ("Fx", "Fz", "My")
#: The free coefficients by default: the nonzero linear ones of ``Aerodynamics.manduca()``.
DEFAULT_TERMS: tuple[str, ...] = (
    "C_L.sin_cos",
    "C_L.sin2_cos",
    "C_D.sin_cos",
    "C_D.sin3",
    "C_R",
    "added_mass.translational",
    "added_mass.pitch",
)
#: The candidates of ``terms="auto"``, in the order they are tried: the default terms, then the
#: other linear coefficients of the SI's polar basis (``sin a cos a``, ``sin^2 a cos a``,
#: ``sin^3 a``, ``1`` for lift and drag) and the rotational damping: twelve in all.
AUTO_CANDIDATES: tuple[str, ...] = (
    *DEFAULT_TERMS,
    "C_L.sin3",
    "C_L.one",
    "C_D.sin2_cos",
    "C_D.one",
    "rotational_drag",
)
#: Coefficients the force is not linear in: fitted by ``scipy.optimize.least_squares``.
NONLINEAR: frozenset[str] = frozenset({"wagner.scale"})
#: Above this condition number of the column-normalised design, terms are flagged as collinear.
COLLINEAR_CONDITION = 1e6
#: The default weights: time course and means (see :func:`weights_of`), each component 1.
DEFAULT_WEIGHTS: dict[str, float] = {"time": 1.0, "mean": 1.0}

TermsOf = Callable[..., Any]


def means_of(means: Any, weights: Mapping[str, float] | None) -> tuple[bool, float | None]:
    """``(exact, weight)`` of the ``means`` argument: ``"exact"``, or a finite weight >= 0 of
    the mean rows (``weights["mean"]``'s meaning); the weight is None when not given.

    An explicit ``weights["mean"]`` with ``means="exact"`` asks for that finite weight (as it
    did before ``means`` existed).

    Raises
    ------
    InputError
        ``means`` is neither ``"exact"`` nor a finite number >= 0, or it and ``weights["mean"]``
        disagree.
    """
    given = None if weights is None or "mean" not in weights else float(weights["mean"])
    if isinstance(means, str):
        if means != "exact":
            raise InputError(f"means must be 'exact' or a weight >= 0, got {means!r}")
        return (given is None), given
    if isinstance(means, bool) or not isinstance(means, (int, float)):
        raise InputError(f"means must be 'exact' or a weight >= 0, got {means!r}")
    w = float(means)
    if not np.isfinite(w) or w < 0:
        raise InputError(f"means must be 'exact' or a finite weight >= 0, got {means!r}")
    if given is not None and given != w:
        raise InputError(f"means={w:g} and weights['mean']={given:g} disagree; give one")
    return False, w


def default_aerodynamics() -> Any:
    """``mothbem.Aerodynamics.manduca()`` (the model is imported when the calibration runs, not
    when :mod:`mothbem.calibration` is: the records can be read without the kernel)."""
    from mothbem.model import Aerodynamics

    return Aerodynamics.manduca()


def default_terms_of() -> TermsOf:
    """``mothbem.term_forces`` (imported when the calibration runs)."""
    from mothbem.model import term_forces

    return term_forces


def free_terms(
    values: Mapping[str, float], terms: Sequence[str] | str | None, fixed: Sequence[str] | None
) -> tuple[list[str], list[str]]:
    """The free linear and free nonlinear coefficient names; for ``terms="auto"`` the
    candidates of the selection (:data:`AUTO_CANDIDATES` the model has, less ``fixed``).

    Raises
    ------
    InputError
        If a name in ``terms`` or ``fixed`` is not a coefficient of the model, or appears twice,
        or nothing is left free.
    """
    known = list(values)
    if isinstance(terms, str):
        if terms != "auto":
            raise InputError(f"terms must be 'auto' or a list of term names, got {terms!r}")
        terms = [n for n in AUTO_CANDIDATES if n in values]
    names = list(DEFAULT_TERMS if terms is None else terms)
    for where, group in (("terms", names), ("fixed", list(fixed or ()))):
        for n in group:
            if not isinstance(n, str) or n not in values:
                raise InputError(f"{where}: unknown term name {n!r}; the model has {known}")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f"terms: {dup} named more than once")
    held = set(fixed or ())
    free = [n for n in names if n not in held]
    if not free:
        raise InputError("terms: every named term is fixed; nothing to calibrate")
    return [n for n in free if n not in NONLINEAR], [n for n in free if n in NONLINEAR]


def weights_of(weights: Mapping[str, float] | None, components: Sequence[str]) -> dict[str, float]:
    """The weights, defaults filled in.

    Keys: ``"time"`` multiplies every per-sample row; ``"mean"`` multiplies each record's mean
    row, which is also weighted by the record's number of samples N, so an error in the mean
    counts as much as the same error at every sample (the default, ``time = mean = 1``, thus
    weights the means as much again as the whole time course and never trades them away for
    shape); a component name (``"Fx"``, ..., ``"Mz"``) multiplies that component's rows (0
    leaves it out). Every component is first divided by the RMS of its data over all records,
    so forces and moments count alike.

    Raises
    ------
    InputError
        An unknown key or a weight that is negative or not finite.
    """
    out = dict(DEFAULT_WEIGHTS)
    out.update({c: 1.0 for c in components})
    for k, v in (weights or {}).items():
        if k not in DEFAULT_WEIGHTS and k not in COMPONENTS:
            raise InputError(f"weights: unknown key {k!r}; use 'time', 'mean' or {COMPONENTS}")
        x = float(v)
        if not np.isfinite(x) or x < 0:
            raise InputError(f"weights[{k!r}] must be finite and >= 0, got {v!r}")
        out[k] = x
    if out["time"] == 0 and out["mean"] == 0:
        raise InputError("weights: 'time' and 'mean' cannot both be 0")
    return out


@dataclass(frozen=True)
class Block:
    """One record on its kinematics' samples.

    Attributes
    ----------
    name : str
    t : ndarray (N,)
    data : ndarray (N, 6)
        Force and moment of the record, both wings, body frame (moment NaN when absent).
    basis : ndarray (n_terms, N, 6)
        Each term's force and moment at unit coefficient.
    names : tuple of str
        The terms of ``basis``.
    wagner_dscale : ndarray (N,) or None
        ``d ln W / d scale`` of the lift terms' Wagner factor per sample
        (:attr:`mothbem.model.results.TermForces.wagner_dscale`).
    """

    name: str
    t: Array
    data: Array
    basis: Array
    names: tuple[str, ...]
    wagner_dscale: Array | None = None

    def predict_dscale(self, values: Mapping[str, float]) -> Array:
        """``d predict(values) / d wagner.scale``, (N, 6): the lift terms' part times each
        sample's ``d ln W / d scale`` (the model is linear in the other coefficients)."""
        if self.wagner_dscale is None:
            raise InputError(f"record {self.name!r}: its term forces carry no Wagner slope")
        lift = {n: v for n, v in values.items() if n.startswith("C_L.")}
        return self.predict(lift) * np.asarray(self.wagner_dscale)[:, None]

    def predict(self, values: Mapping[str, float]) -> Array:
        """The model's (N, 6) force and moment with these coefficient values."""
        c = np.array([float(values.get(n, 0.0)) for n in self.names])
        return np.einsum("k,kij->ij", c, self.basis)


def block_of(
    kinematics: Any,
    basis: Any,
    data: tuple[Array, Array | None],
    name: str,
) -> Block:
    """A :class:`Block` from a term provider's answer and the resampled record."""
    force, moment = data
    y = np.full((force.shape[0], 6), np.nan)
    y[:, :3] = force
    if moment is not None:
        y[:, 3:] = moment
    b = np.concatenate([np.asarray(basis.force), np.asarray(basis.moment)], axis=2)
    slope = getattr(basis, "wagner_dscale", None)
    return Block(name, np.asarray(basis.t, float), y, b, tuple(basis.names), slope)


def record_blocks(
    moth: Any,
    data: Sequence[Any],
    aerodynamics: Any,
    needed: Sequence[str],
    terms_of: TermsOf,
    model_kw: Mapping[str, Any],
) -> list[Block]:
    """Every ``(kinematics, ForceRecord)`` pair as a :class:`Block`.

    Raises
    ------
    InputError
        ``data`` is not a non-empty list of pairs, or a record fails its checks (named).
    """
    from mothbem.calibration.records import ForceRecord

    if isinstance(data, (str, bytes)) or not isinstance(data, Sequence) or not data:
        raise InputError("data must be a non-empty list of (kinematics, ForceRecord) pairs")
    blocks = []
    for i, pair in enumerate(data):
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise InputError(f"data[{i}] must be a (kinematics, ForceRecord) pair")
        kin, rec = pair
        if not isinstance(rec, ForceRecord):
            raise InputError(f"data[{i}][1] must be a ForceRecord, got {type(rec).__name__}")
        name = rec.name or f"#{i}"
        if not hasattr(kin, "period"):
            raise InputError(f"record {name!r}: its kinematics is a {type(kin).__name__}")
        rec.check_period(float(kin.period))
        tf = terms_of(moth, kin, aerodynamics=aerodynamics, terms=list(needed), **model_kw)
        blocks.append(block_of(kin, tf, rec.resample(tf.t, float(kin.period)), name))
    return blocks


def component_scales(blocks: Sequence[Block]) -> Array:
    """RMS of each component's data over all records (1 where there are none or all zero)."""
    out = np.ones(6)
    for j in range(6):
        vals = np.concatenate([b.data[:, j] for b in blocks])
        vals = vals[np.isfinite(vals)]
        if vals.size and np.sqrt(np.mean(vals**2)) > 0:
            out[j] = float(np.sqrt(np.mean(vals**2)))
    return out


def stacked(
    block: Block,
    free: Sequence[str],
    values: Mapping[str, float],
    components: Sequence[str],
    w: Mapping[str, float],
    scales: Array,
) -> tuple[Array, Array]:
    """One record's weighted rows ``(X, y)``: time rows then mean rows, per component.

    ``y`` is the data minus the fixed terms' force; components the record lacks (its moment
    not given) are left out.
    """
    idx = [block.names.index(n) for n in free]
    fixed = {n: v for n, v in values.items() if n not in free}
    rest = block.predict(fixed)
    xs, ys = [], []
    n = block.t.shape[0]
    for c in components:
        j = COMPONENTS.index(c)
        if w[c] == 0 or not np.all(np.isfinite(block.data[:, j])):
            continue
        xj = block.basis[idx, :, j].T / scales[j]
        yj = (block.data[:, j] - rest[:, j]) / scales[j]
        st, sm = np.sqrt(w["time"] * w[c]), np.sqrt(w["mean"] * w[c] * n)
        xs += [st * xj, sm * xj.mean(axis=0, keepdims=True)]
        ys += [st * yj, sm * np.atleast_1d(yj.mean())]
    if not xs:
        return np.zeros((0, len(free))), np.zeros(0)
    return np.vstack(xs), np.concatenate(ys)


def mean_rows(
    block: Block,
    free: Sequence[str],
    values: Mapping[str, float],
    components: Sequence[str],
    w: Mapping[str, float],
    scales: Array,
) -> tuple[Array, Array, Array]:
    """One record's wingstroke means as constraint rows: ``(a, d, present)`` with ``a`` (C, p)
    the mean of each term's normalised force per component, ``d`` (C,) the data's mean less the
    fixed terms', and ``present`` (C,) whether the record has that component (rows of absent
    components are 0). Components in the order of ``components``."""
    idx = [block.names.index(n) for n in free]
    fixed = {n: v for n, v in values.items() if n not in free}
    rest = block.predict(fixed)
    a, d = np.zeros((len(components), len(free))), np.zeros(len(components))
    present = np.zeros(len(components), bool)
    for i, c in enumerate(components):
        j = COMPONENTS.index(c)
        if w[c] == 0 or not np.all(np.isfinite(block.data[:, j])):
            continue
        a[i] = block.basis[idx, :, j].mean(axis=1) / scales[j]
        d[i] = (block.data[:, j] - rest[:, j]).mean() / scales[j]
        present[i] = True
    return a, d, present


def with_data(block: Block, data: Array, name: str) -> Block:
    """``block``'s terms with other data (another wingstroke of the same record)."""
    return Block(name, block.t, data, block.basis, block.names, block.wagner_dscale)


def merge_blocks(blocks: Sequence[Block], name: str) -> Block:
    """Blocks of the same terms joined along their samples, as one block called ``name``."""
    slopes = [b.wagner_dscale for b in blocks if b.wagner_dscale is not None]
    return Block(
        name,
        np.concatenate([b.t for b in blocks]),
        np.concatenate([b.data for b in blocks]),
        np.concatenate([b.basis for b in blocks], axis=1),
        blocks[0].names,
        np.concatenate(slopes) if len(slopes) == len(blocks) else None,
    )


def warn_collinear(cond: float, bad: Sequence[str], where: str) -> None:
    """Issue :class:`CollinearTermsWarning` when the condition number is above
    :data:`COLLINEAR_CONDITION` (or infinite)."""
    if bad or not cond <= COLLINEAR_CONDITION:
        warnings.warn(
            f"{where}: terms {list(bad)} cannot be told apart on these data (condition number "
            f"{cond:.3g} of the normalised design, above {COLLINEAR_CONDITION:g}): fix some of "
            "them, or add records whose kinematics differ",
            CollinearTermsWarning,
            stacklevel=3,
        )


def condition(x: Array, names: Sequence[str]) -> tuple[float, list[str]]:
    """Condition number of the column-normalised design and the terms it cannot tell apart."""
    norms = np.linalg.norm(x, axis=0)
    if np.any(norms == 0):
        return float("inf"), [n for n, v in zip(names, norms) if v == 0]
    _, s, vt = np.linalg.svd(x / norms, full_matrices=False)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    if not cond > COLLINEAR_CONDITION:
        return cond, []
    bad = np.zeros(len(names), bool)
    for k in range(len(s)):
        if s[k] == 0 or s[0] / s[k] > COLLINEAR_CONDITION:
            bad |= np.abs(vt[k]) > 0.1
    return cond, [n for n, b in zip(names, bad) if b]


__all__ = [
    "COMPONENTS",
    "SAGITTAL",
    "DEFAULT_TERMS",
    "AUTO_CANDIDATES",
    "DEFAULT_WEIGHTS",
    "MeansNotExactWarning",
    "means_of",
    "mean_rows",
    "with_data",
    "NONLINEAR",
    "COLLINEAR_CONDITION",
    "CollinearTermsWarning",
    "Block",
    "block_of",
    "record_blocks",
    "component_scales",
    "condition",
    "merge_blocks",
    "warn_collinear",
    "default_aerodynamics",
    "default_terms_of",
    "free_terms",
    "stacked",
    "weights_of",
]
