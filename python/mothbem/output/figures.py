"""Figures (matplotlib, no display needed): the wing and its strips, kinematic traces (SI Figs.
S4-S5), force components over the wingstroke (S6-S8), configuration comparisons (S9) and
aerodynamic against inertial force (S10). Each function draws into a new figure (or given
axes), saves it when given a ``path`` (PNG, SVG or PDF by the suffix) and returns it."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Wing
from mothbem.geometry.outline import WingGeometry
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.model.results import COMPONENTS, EvaluationResult

_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


def plot_wing(
    wing_or_geometry: Wing | WingGeometry,
    ax: Any = None,
    path: str | os.PathLike[str] | None = None,
    *,
    title: str | None = None,
    strip_every: int = 1,
) -> Any:
    """Draw a wing: outline, strips, pitching axis and quarter-chord line.

    The span (r, the wing frame's y) runs to the right and the chord axis (x, positive toward
    the leading edge) up, in mm, at equal scale. Each strip is drawn as the model sees it: a
    segment from its leading edge (``x = e``) back by its chord ``c``. A
    :class:`~mothbem.geometry.outline.WingGeometry` adds the combined outline and the placed fore- and
    hindwing outlines.

    Parameters
    ----------
    wing_or_geometry : Wing or WingGeometry
        What to draw.
    ax : matplotlib Axes, optional
        Axes to draw into; by default a new figure (not registered with pyplot).
    path : path-like, optional
        Save the figure there; the format follows the suffix (``.png``, ``.svg``, ``.pdf``).
    title : str, optional
        Axes title; by default the wing's R, S, AR and r2/R.
    strip_every : int
        Draw every n-th strip (200 strips are dense at small sizes).

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    ValueError
        For something that is neither a Wing nor a WingGeometry, or an unknown file suffix.
    """
    from matplotlib.collections import LineCollection

    if isinstance(wing_or_geometry, WingGeometry):
        geom: WingGeometry | None = wing_or_geometry
        wing = wing_or_geometry.wing
    elif isinstance(wing_or_geometry, Wing):
        geom, wing = None, wing_or_geometry
    else:
        raise InputError(
            "plot_wing needs a mothbem.Wing or a WingGeometry, got "
            f"{type(wing_or_geometry).__name__}"
        )
    fmt = None
    if path is not None:
        fmt = _FORMATS.get(Path(path).suffix.lower())
        if fmt is None:
            raise InputError(
                f"{path}: unknown figure format {Path(path).suffix!r}: use {', '.join(_FORMATS)}"
            )
    if isinstance(strip_every, bool) or not isinstance(strip_every, int) or strip_every < 1:
        raise InputError(f"strip_every must be an integer >= 1, got {strip_every!r}")

    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 4.0), layout="constrained")
        ax = fig.add_subplot()
    mm = 1e3
    r, c, e = wing.r * mm, wing.c * mm, wing.e * mm
    sel = np.flatnonzero(c > 0)[::strip_every]
    segs = np.stack(
        [np.column_stack([r[sel], e[sel]]), np.column_stack([r[sel], e[sel] - c[sel]])], axis=1
    )
    ax.add_collection(LineCollection(list(segs), colors="0.7", linewidths=0.6, label="strips"))

    if geom is not None:
        for poly, style, label in (
            (geom.fore, dict(color="tab:blue", lw=0.8, ls=":"), "forewing"),
            (geom.hind, dict(color="tab:purple", lw=0.8, ls=":"), "hindwing"),
        ):
            if poly is not None and geom.hind is not None:  # a lone forewing is the outline
                x, y = np.asarray(poly.exterior.coords).T * mm
                ax.plot(y, x, label=label, **style)
        rings = [geom.polygon.exterior, *geom.polygon.interiors]
        for i, ring in enumerate(rings):
            x, y = np.asarray(ring.coords).T * mm
            ax.plot(y, x, color="k", lw=1.2, label="outline" if i == 0 else None)

    big_r = wing.length * mm
    # The quarter-chord line is drawn wide and pale under the dashed axis, so that both show
    # where they coincide (a wing pitching about its quarter chord).
    ax.plot(
        [0.0, big_r],
        [0.0, 0.0],
        color="k",
        ls="--",
        lw=1.0,
        zorder=3,
        label="pitching axis (x = 0)",
    )
    on = c > 0
    ax.plot(
        r[on],
        (e - c / 4.0)[on],
        color="tab:green",
        lw=3.5,
        alpha=0.55,
        zorder=2,
        solid_capstyle="butt",
        label="quarter chord",
    )
    ax.plot([0.0], [0.0], "o", color="tab:blue", ms=4, label="hinge")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("span r (mm)")
    ax.set_ylabel("chord axis x (mm), leading edge up")
    if title is None:
        title = (
            f"{wing.name + ': ' if wing.name else ''}R = {big_r:.2f} mm, "
            f"S = {wing.area * mm**2:.1f} mm$^2$, AR = {wing.aspect_ratio:.2f}, "
            f"$r_2/R$ = {wing.r2 / wing.length:.3f}, {wing.n_strips} strips"
        )
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    if path is not None:
        ax.figure.savefig(path, format=fmt, dpi=150)
    return ax


#: Colours of the SI's force figures: total black, translational cyan, rotational gold,
#: added mass pink.
COLOURS = {"total": "k", "translational": "c", "rotational": "goldenrod", "added_mass": "hotpink"}


_LABELS = {
    "chi": r"$\chi$ (deg)",
    "beta": r"$\beta$ (deg)",
    "phi": r"$\phi$ (deg)",
    "theta": r"$\theta$ (deg)",
    "alpha": r"$\alpha$ (deg)",
    "u": "u (m/s)",
    "w": "w (m/s)",
}


def _format(path: str | os.PathLike[str] | None) -> str | None:
    if path is None:
        return None
    fmt = _FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise InputError(
            f"{path}: unknown figure format {Path(path).suffix!r}: use {', '.join(_FORMATS)}"
        )
    return fmt


def _new(nrows: int, ncols: int, size: tuple[float, float]) -> tuple[Any, Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def _save(fig: Any, path: str | os.PathLike[str] | None, fmt: str | None) -> None:
    if path is not None:
        fig.savefig(path, format=fmt, dpi=150)


def _phase(n: int) -> np.ndarray:
    return np.arange(n + 1) / n


def plot_kinematics(
    mean: Kinematics,
    wingstrokes: Any = (),
    *,
    path: str | os.PathLike[str] | None = None,
    title: str | None = None,
    samples: int = 200,
) -> Any:
    """Kinematic traces over one normalised wingstroke (SI Figs. S4-S5).

    Parameters
    ----------
    mean : Kinematics
        Drawn bold (the species or individual mean).
    wingstrokes : sequence of Kinematics, optional
        Drawn thin and transparent (every recorded wingstroke).
    path : path-like, optional
        Where to save.
    """
    fmt = _format(path)
    if not isinstance(mean, Kinematics):
        raise InputError(f"mean must be a mothbem.Kinematics, got {type(mean).__name__}")
    fig, axes = _new(2, 4, (11.0, 5.0))
    ph = _phase(samples)
    for i, v in enumerate(VARIABLES):
        ax = axes.flat[i]
        k = np.degrees(1.0) if v not in ("u", "w") else 1.0
        for ws in wingstrokes:
            ax.plot(ph, k * ws(v, ph * ws.period), color="tab:blue", lw=0.6, alpha=0.25)
        ax.plot(ph, k * mean(v, ph * mean.period), color="k", lw=2.0)
        ax.set_ylabel(_LABELS[v])
        ax.set_xlabel("t / T")
    ax = axes.flat[7]
    ax.axis("off")
    ax.text(
        0.0,
        0.5,
        f"n = {mean.n:.2f} Hz\n$\\beta_r$ = {np.degrees(mean.beta_r):.2f} deg\n"
        f"{len(wingstrokes)} wingstrokes",
        fontsize=10,
        va="center",
    )
    fig.suptitle(title or (mean.name or "kinematics"), fontsize=10)
    _save(fig, path, fmt)
    return fig


def _check_result(result: Any) -> EvaluationResult:
    if not isinstance(result, EvaluationResult):
        raise InputError(f"result must be a mothbem EvaluationResult, got {type(result).__name__}")
    return result


def _closed(res: EvaluationResult, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Phase t/T over one closed period (the first sample repeated at t/T = 1) and ``x``."""
    t = res.t
    period = (t[-1] - t[0]) * res.n_samples / (res.n_samples - 1) if res.n_samples > 1 else 1.0
    return np.append(t - t[0], period) / period, np.append(x, x[:1], axis=0)


def plot_forces(
    result: EvaluationResult,
    *,
    path: str | os.PathLike[str] | None = None,
    title: str | None = None,
) -> Any:
    """Force components over the wingstroke, both wings, normalised by the weight (SI S6-S8)."""
    res = _check_result(result)
    fmt = _format(path)
    fig, axes = _new(1, 2, (10.0, 3.8))
    for j, (comp, lab) in enumerate(((0, "$F_x$ / mg (forward +)"), (2, "$F_z$ / mg (down +)"))):
        ax = axes[0, j]
        for name in COMPONENTS:
            x, y = _closed(res, res.components[name].force[:, comp] / res.weight)
            ax.plot(x, y, color=COLOURS[name], lw=1.2, label=name.replace("_", " "))
        x, y = _closed(res, res.force[:, comp] / res.weight)
        ax.plot(x, y, color=COLOURS["total"], lw=2.0, label="total")
        ax.axhline(res.force_mean[comp] / res.weight, color="k", ls=":", lw=0.8, label="mean")
        ax.set_xlabel("t / T")
        ax.set_ylabel(lab)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title or "aerodynamic force components", fontsize=10)
    _save(fig, path, fmt)
    return fig


def plot_aero_inertial(
    result: EvaluationResult,
    *,
    path: str | os.PathLike[str] | None = None,
    title: str | None = None,
) -> Any:
    """Total aerodynamic (solid) against inertial (dashed) force, normalised by weight (S10)."""
    res = _check_result(result)
    fmt = _format(path)
    fig, axes = _new(1, 2, (10.0, 3.8))
    for j, (comp, lab) in enumerate(((0, "$F_x$ / mg"), (2, "$F_z$ / mg"))):
        ax = axes[0, j]
        x, y = _closed(res, res.force[:, comp] / res.weight)
        ax.plot(x, y, color="k", lw=1.8, label="aerodynamic")
        x, y = _closed(res, res.inertial_force[:, comp] / res.weight)
        ax.plot(x, y, color="tab:red", ls="--", lw=1.5, label="inertial")
        ax.set_xlabel("t / T")
        ax.set_ylabel(lab)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title or "aerodynamic and inertial force", fontsize=10)
    _save(fig, path, fmt)
    return fig


def plot_configurations(
    results: dict[str, EvaluationResult],
    *,
    path: str | os.PathLike[str] | None = None,
    title: str | None = None,
) -> Any:
    """Total force over the wingstroke for several model configurations (SI Fig. S9)."""
    if not results:
        raise InputError("results is empty: nothing to compare")
    fmt = _format(path)
    fig, axes = _new(1, 2, (10.0, 3.8))
    styles = ["-", "--", ":", "-."]
    for i, (label, res) in enumerate(results.items()):
        res = _check_result(res)
        for j, comp in enumerate((0, 2)):
            x, y = _closed(res, res.force[:, comp] / res.weight)
            axes[0, j].plot(x, y, ls=styles[i % len(styles)], lw=1.4, label=label)
    axes[0, 0].set_ylabel("$F_x$ / mg")
    axes[0, 1].set_ylabel("$F_z$ / mg")
    for ax in axes.flat:
        ax.set_xlabel("t / T")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title or "model configurations", fontsize=10)
    _save(fig, path, fmt)
    return fig


__all__ = [
    "plot_wing",
    "plot_kinematics",
    "plot_forces",
    "plot_aero_inertial",
    "plot_configurations",
]
