"""The result of a calibration: coefficients with their uncertainty, the calibrated
aerodynamics, scores against the data, and saving and loading (TOML with provenance)."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.optional import optional_import
from mothbem.calibration.design import COMPONENTS, Block, merge_blocks
from mothbem.exceptions import InputError
from mothbem.provenance import Provenance

Array = NDArray[np.float64]

#: What a score row holds besides its record and component.
SCORES: tuple[str, ...] = ("r", "nrmsd", "mean_ratio")


def score(model: Array, data: Array) -> dict[str, float]:
    """Agreement of a model series with data: Pearson r, NRMSD and the ratio of means.

    ``nrmsd`` is the RMS of ``model - data`` over the range ``max - min`` of the data;
    ``mean_ratio`` is ``mean(model) / mean(data)``. Undefined figures (constant data, zero mean)
    are NaN.
    """
    model, data = np.asarray(model, float), np.asarray(data, float)
    rng = float(data.max() - data.min())
    sd_m, sd_d = float(model.std()), float(data.std())
    r = float(np.corrcoef(model, data)[0, 1]) if sd_m > 0 and sd_d > 0 else float("nan")
    nrmsd = float(np.sqrt(np.mean((model - data) ** 2)) / rng) if rng > 0 else float("nan")
    md = float(data.mean())
    ratio = float(model.mean() / md) if md != 0 else float("nan")
    return {"r": r, "nrmsd": nrmsd, "mean_ratio": ratio}


def score_rows(
    blocks: Sequence[Block],
    values: Mapping[str, float],
    default: Mapping[str, float],
    components: Sequence[str],
    default_blocks: Sequence[Block] | None = None,
) -> list[dict[str, Any]]:
    """Scores per record and component of the calibrated (``values``) and default model."""
    rows = []
    for i, b in enumerate(blocks):
        pred = b.predict(values)
        base = (default_blocks[i] if default_blocks is not None else b).predict(default)
        for c in components:
            j = COMPONENTS.index(c)
            if not np.all(np.isfinite(b.data[:, j])):
                continue
            row: dict[str, Any] = {"record": b.name, "component": c}
            row.update(score(pred[:, j], b.data[:, j]))
            row.update(model_mean=float(pred[:, j].mean()), data_mean=float(b.data[:, j].mean()))
            row.update({f"{k}_default": v for k, v in score(base[:, j], b.data[:, j]).items()})
            rows.append(row)
    return rows


@dataclass(frozen=True)
class TermChoice:
    """Whether a candidate term was kept, and why (:attr:`Calibration.selection`).

    Attributes
    ----------
    term : str
    kept : bool
    reason : str
        ``"given in terms="``; or, for ``terms="auto"``, the identifiability check's or the
        cross-validation's verdict with its figure.
    """

    term: str
    kept: bool
    reason: str


def summarise(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    """Per component, the mean over the rows (records or held-out groups) of ``r`` and
    ``mean_ratio`` (NaN figures left out), and ``pooled_mean_ratio``: the records' summed
    model means over their summed data means (the ratio the pooled means are held at; NaN
    for rows without the means, as read from files written before they were kept)."""
    out: dict[str, dict[str, float]] = {}
    for c in COMPONENTS:
        sub = [r for r in rows if r["component"] == c]
        if not sub:
            continue
        out[c] = {}
        for k in ("r", "mean_ratio"):
            v = np.array([float(r[k]) for r in sub])
            v = v[np.isfinite(v)]
            out[c][k] = float(v.mean()) if v.size else float("nan")
        if all("model_mean" in r and "data_mean" in r for r in sub):
            den = sum(float(r["data_mean"]) for r in sub)
            num = sum(float(r["model_mean"]) for r in sub)
            out[c]["pooled_mean_ratio"] = num / den if den != 0 else float("nan")
        else:
            out[c]["pooled_mean_ratio"] = float("nan")
    return out


@dataclass(frozen=True)
class FitState:
    """What a calibration keeps of its data for :meth:`Calibration.cross_validate` and
    :meth:`Calibration.plot` (not saved)."""

    blocks: tuple[Block, ...]
    default_blocks: tuple[Block, ...]
    free: tuple[str, ...]
    components: tuple[str, ...]
    default: Mapping[str, float]
    refit: Callable[[Sequence[int]], dict[str, float]]
    pooled: bool = False


@dataclass(frozen=True)
class Calibration:
    """Calibrated coefficients of the quasi-steady model (:func:`mothbem.calibrate`).

    Attributes
    ----------
    coefficients : dict of str to float
        The calibrated (free) coefficients.
    standard_errors : dict of str to float
        From the residual variance and ``(X^T W X)^-1`` of the weighted design (inf for terms
        that cannot be told apart). They treat the residuals as independent, which the samples
        of a time series are not: :attr:`intervals` are the safer guide.
    intervals : dict of str to (float, float)
        95 % intervals from a bootstrap that resamples whole records (seeded): the estimate
        plus or minus Student's t (records - 1 degrees of freedom) times the bootstrap standard
        deviation corrected for the number of records
        (:func:`~mothbem.calibration.solve.bootstrap_intervals`); ``+- 1.96`` standard errors
        for nonlinear coefficients and for fewer than 3 records.
    values : dict of str to float
        Every coefficient of the calibrated model (free and fixed).
    default : dict of str to float
        The coefficients it started from (``Aerodynamics.manduca()`` by default).
    fixed : tuple of str
        The coefficients held at their default values.
    scores : list of dict
        Per record and component: ``r``, ``nrmsd``, ``mean_ratio`` of the calibrated model and
        ``r_default``, ``nrmsd_default``, ``mean_ratio_default`` of the default one.
    condition_number : float
        Of the column-normalised weighted design; above 1e6 the terms are flagged collinear.
    collinear : tuple of str
        The terms the data cannot tell apart (empty when none).
    method : str
        ``"lstsq"``, ``"least_squares"`` (bounds or nonlinear terms) or ``"free_flight"``.
    n_records : int
    aerodynamics : object
        The calibrated :class:`mothbem.Aerodynamics`, for :func:`mothbem.evaluate`, trim and
        sweeps (None when this mothbem has no ``Aerodynamics``).
    provenance : Provenance
    means : str
        How the records' wingstroke means were held: ``"exact"`` (each record's, as equality
        constraints or, where there are too many for that, met anyway); ``"pooled"`` (their
        mean over the records exactly, each record's weighted); or ``"weighted"`` (rows of
        the least squares, ``means=<weight>``).
    selection : tuple of TermChoice
        Every candidate term, kept or not, and why.
    cv_scores : list of dict
        Score rows (as :attr:`scores`, with the ``fold``) of each record, or each wingstroke of
        a single record, predicted by the fit on the others; empty when there is only one.
    cross_validation : str
        What :attr:`cv_scores` left out in turn (``"leave-one-record-out, 4 records"``, ...).
    """

    coefficients: dict[str, float]
    standard_errors: dict[str, float]
    intervals: dict[str, tuple[float, float]]
    values: dict[str, float]
    default: dict[str, float]
    fixed: tuple[str, ...]
    scores: list[dict[str, Any]]
    condition_number: float
    collinear: tuple[str, ...]
    method: str
    n_records: int
    aerodynamics: Any = field(default=None, repr=False, compare=False)
    provenance: Provenance = field(default_factory=Provenance, repr=False, compare=False)
    state: FitState | None = field(default=None, repr=False, compare=False)
    means: str = "weighted"
    selection: tuple[TermChoice, ...] = ()
    cv_scores: list[dict[str, Any]] = field(default_factory=list)
    cross_validation: str = ""

    @property
    def kept(self) -> tuple[str, ...]:
        """The calibrated (free) terms, in order."""
        return tuple(self.coefficients)

    def summary(self) -> dict[str, dict[str, dict[str, float]]]:
        """In-sample and cross-validated ``r`` and ``mean_ratio`` per component, each the mean
        over the records (or held-out groups), and ``pooled_mean_ratio`` (summed model means
        over summed data means, 1 in-sample when the pooled means are held):
        ``{"in_sample": {"Fx": {"r": ..., "mean_ratio": ..., "pooled_mean_ratio": ...}, ...},
        "cross_validated": {...}}`` (the latter empty without :attr:`cv_scores`)."""
        return {"in_sample": summarise(self.scores), "cross_validated": summarise(self.cv_scores)}

    def table(self) -> list[dict[str, Any]]:
        """One row per free coefficient: name, default, value, standard error, interval."""
        return [
            {
                "term": k,
                "default": self.default.get(k, float("nan")),
                "value": v,
                "standard_error": self.standard_errors[k],
                "low": self.intervals[k][0],
                "high": self.intervals[k][1],
            }
            for k, v in self.coefficients.items()
        ]

    def to_pandas(self) -> Any:
        """The coefficient table as a ``pandas.DataFrame`` indexed by term (pandas needed).

        Raises
        ------
        MissingDependencyError
            If pandas is not installed.
        """
        pd = optional_import("pandas", "Calibration.to_pandas")
        return pd.DataFrame(self.table()).set_index("term")

    def scores_frame(self) -> Any:
        """:attr:`scores` as a ``pandas.DataFrame`` (pandas needed).

        Raises
        ------
        MissingDependencyError
            If pandas is not installed.
        """
        pd = optional_import("pandas", "Calibration.scores_frame")
        return pd.DataFrame(self.scores)

    def _state(self, what: str) -> FitState:
        if self.state is None:
            raise InputError(f"{what} needs the data: this calibration was loaded from a file")
        return self.state

    def cross_validate(self, folds: int = 5, *, seed: int | None = 0) -> list[dict[str, Any]]:
        """Scores on held-out records: the records split into ``folds`` groups, each fitted on
        the others and scored on itself (nonlinear coefficients held at their calibrated values).

        Parameters
        ----------
        folds : int
            2 to the number of records (that many is leave-one-out).
        seed : int, optional
            Shuffles the records before splitting.

        Returns
        -------
        list of dict
            Score rows as :attr:`scores`, with the ``fold``.

        Raises
        ------
        InputError
            If ``folds`` is not in [2, number of records], or the calibration was loaded.
        """
        st = self._state("cross_validate")
        k = len(st.blocks)
        if isinstance(folds, bool) or not isinstance(folds, int) or not 2 <= folds <= k:
            raise InputError(f"folds must be an integer in [2, {k}] (the records), got {folds!r}")
        order = np.random.default_rng(seed).permutation(k)
        rows = []
        for f, held in enumerate(np.array_split(order, folds)):
            train = [int(i) for i in order if i not in set(held.tolist())]
            values = {**self.values, **st.refit(train)}
            sub = [st.blocks[i] for i in held]
            base = [st.default_blocks[i] for i in held]
            if st.pooled:  # one-sample blocks (wingstroke means): score them together
                sub = [merge_blocks(sub, f"held-out wingstrokes, fold {f}")]
                base = [merge_blocks(base, sub[0].name)]
            for row in score_rows(sub, values, st.default, st.components, base):
                rows.append({"fold": f, **row})
        return rows

    def plot(self, path: str | os.PathLike[str] | None = None, *, record: int = 0) -> Any:
        """Model against data over the wingstroke, one panel per component, with the default
        model for comparison (matplotlib).

        Parameters
        ----------
        path : path-like, optional
            Also save the figure there.
        record : int
            Which record.

        Returns
        -------
        matplotlib.figure.Figure

        Raises
        ------
        InputError
            ``record`` out of range, or the calibration was loaded from a file.
        """
        import matplotlib.pyplot as plt

        st = self._state("plot")
        if not 0 <= record < len(st.blocks):
            raise InputError(f"record must be in [0, {len(st.blocks) - 1}], got {record}")
        b, b0 = st.blocks[record], st.default_blocks[record]
        if st.pooled:  # free flight: every wingstroke's mean, against its index
            b = b0 = merge_blocks(st.blocks, "wingstroke means")
        pred, base = b.predict(self.values), b0.predict(st.default)
        comps = [c for c in st.components if np.all(np.isfinite(b.data[:, COMPONENTS.index(c)]))]
        fig, axes = plt.subplots(len(comps), 1, figsize=(6, 2.2 * len(comps)), sharex=True)
        axes = np.atleast_1d(axes)
        if st.pooled:
            phase, style, xlabel = b.t, "o", "wingstroke"
        else:
            phase = (b.t - b.t[0]) / (b.t[-1] - b.t[0] + (b.t[1] - b.t[0]))
            style, xlabel = "-", "phase of the wingstroke (0 = start of the downstroke)"
        for ax, c in zip(axes, comps):
            j = COMPONENTS.index(c)
            unit = "N" if c.startswith("F") else "N m"
            ax.plot(phase, b.data[:, j], "k.", ms=2, label="data")
            ax.plot(phase, pred[:, j], "C0" + style, ms=3, label="calibrated")
            ax.plot(phase, base[:, j], "C3" + style, ms=3, mfc="none", label="default")
            ax.set_ylabel(f"{c} ({unit})" + (", + down" if c == "Fz" else ""))
        axes[0].set_title(f"{b.name}: model against data")
        axes[0].legend(fontsize=8)
        axes[-1].set_xlabel(xlabel)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path)
        return fig

    def to_toml(self, path: str | os.PathLike[str]) -> Path:
        """Save as TOML: ``[calibration]``, ``[coefficients]``, ``[standard_errors]``,
        ``[intervals]``, ``[aerodynamics]`` (every coefficient), ``[[scores]]`` and
        ``[provenance]``; written atomically.

        Raises
        ------
        InputError
            If the file cannot be written.
        """
        import tomli_w

        from mothbem._util.files import atomic_write_text, check_writable, jsonable

        p = Path(path)
        check_writable(p)

        def num(x: float) -> float | str:
            return float(x) if np.isfinite(x) else str(float(x))

        doc = {
            "calibration": {
                "method": self.method,
                "n_records": self.n_records,
                "condition_number": num(self.condition_number),
                "fixed": list(self.fixed),
                "collinear": list(self.collinear),
                "means": self.means,
                "cross_validation": self.cross_validation,
            },
            "selection": [
                {"term": c.term, "kept": c.kept, "reason": c.reason} for c in self.selection
            ],
            "coefficients": {k: float(v) for k, v in self.coefficients.items()},
            "standard_errors": {k: num(v) for k, v in self.standard_errors.items()},
            "intervals": {k: [num(a), num(b)] for k, (a, b) in self.intervals.items()},
            "default": {k: float(v) for k, v in self.default.items()},
            "aerodynamics": {k: float(v) for k, v in self.values.items()},
            "scores": [
                {k: (num(v) if isinstance(v, float) else v) for k, v in jsonable(r).items()}
                for r in self.scores
            ],
            "cv_scores": [
                {k: (num(v) if isinstance(v, float) else v) for k, v in jsonable(r).items()}
                for r in self.cv_scores
            ],
            "provenance": self.provenance.toml_dict(),
        }
        text = "# mothbem calibration (SI units)\n" + tomli_w.dumps(doc)
        return atomic_write_text(p, text)

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Calibration:
        """Load a calibration saved by :meth:`to_toml` (without its data: no plot or
        cross-validation).

        Raises
        ------
        FileFormatError
            The file cannot be read, is not TOML or lacks a table (named).
        """
        import tomllib

        from mothbem._util.files import read_text
        from mothbem.exceptions import FileFormatError

        text = read_text(path, "calibration TOML")
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise FileFormatError(f"{path}: not TOML: {exc}") from None
        for key in ("calibration", "coefficients", "aerodynamics", "default"):
            if key not in doc:
                raise FileFormatError(f"{path}: missing the [{key}] table")
        meta = doc["calibration"]
        values = {k: float(v) for k, v in doc["aerodynamics"].items()}
        prov = doc.get("provenance", {})
        return cls(
            coefficients={k: float(v) for k, v in doc["coefficients"].items()},
            standard_errors={k: float(v) for k, v in doc.get("standard_errors", {}).items()},
            intervals={k: (float(v[0]), float(v[1])) for k, v in doc.get("intervals", {}).items()},
            values=values,
            default={k: float(v) for k, v in doc["default"].items()},
            fixed=tuple(meta.get("fixed", ())),
            scores=[_floats(r) for r in doc.get("scores", [])],
            condition_number=float(meta.get("condition_number", "nan")),
            collinear=tuple(meta.get("collinear", ())),
            method=str(meta.get("method", "")),
            n_records=int(meta.get("n_records", 0)),
            aerodynamics=calibrated_aerodynamics(None, values),
            provenance=Provenance(
                inputs=tuple((d["path"], d["sha256"]) for d in prov.get("inputs", [])),
                settings=prov.get("settings", {}),
                status=prov.get("status", "complete"),
                version=prov.get("mothbem", ""),
                created=prov.get("created", ""),
            ),
            means=str(meta.get("means", "weighted")),
            selection=tuple(
                TermChoice(str(c["term"]), bool(c["kept"]), str(c["reason"]))
                for c in doc.get("selection", [])
            ),
            cv_scores=[_floats(r) for r in doc.get("cv_scores", [])],
            cross_validation=str(meta.get("cross_validation", "")),
        )

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={v:.4g}" for k, v in self.coefficients.items())
        return f"Calibration({self.n_records} records, {self.method}, means {self.means}, {body})"


def _floats(row: Mapping[str, Any]) -> dict[str, Any]:
    """A score row read back: the "nan"/"inf" strings :meth:`Calibration.to_toml` writes for
    non-finite figures as floats again."""
    out: dict[str, Any] = {}
    for k, v in row.items():
        out[k] = float(v) if isinstance(v, str) and v in ("nan", "inf", "-inf") else v
    return out


def calibrated_aerodynamics(base: Any, values: Mapping[str, float]) -> Any:
    """``base`` (or ``Aerodynamics.manduca()``) with ``values``."""
    if base is None:
        from mothbem.model import Aerodynamics

        base = Aerodynamics.manduca()
    return base.with_coefficients(dict(values))


__all__ = [
    "SCORES",
    "Calibration",
    "FitState",
    "TermChoice",
    "summarise",
    "calibrated_aerodynamics",
    "score",
    "score_rows",
]
