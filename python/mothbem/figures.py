"""Figures of the morphology (matplotlib, Agg; no display needed)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .morphology import Wing
from .outline import WingGeometry

__all__ = ["plot_wing"]

_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


def plot_wing(wing_or_geometry: Wing | WingGeometry, ax: Any = None,
              path: str | os.PathLike[str] | None = None, *, title: str | None = None,
              strip_every: int = 1) -> Any:
    """Draw a wing: outline, strips, pitching axis and quarter-chord line.

    The span (r, the wing frame's y) runs to the right and the chord axis (x, positive toward
    the leading edge) up, in mm, at equal scale. Each strip is drawn as the model sees it: a
    segment from its leading edge (``x = e``) back by its chord ``c``. A
    :class:`~mothbem.outline.WingGeometry` adds the combined outline and the placed fore- and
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
        raise ValueError("plot_wing needs a mothbem.Wing or a WingGeometry, got "
                         f"{type(wing_or_geometry).__name__}")
    fmt = None
    if path is not None:
        fmt = _FORMATS.get(Path(path).suffix.lower())
        if fmt is None:
            raise ValueError(f"{path}: unknown figure format {Path(path).suffix!r}: use "
                             f"{', '.join(_FORMATS)}")
    if isinstance(strip_every, bool) or not isinstance(strip_every, int) or strip_every < 1:
        raise ValueError(f"strip_every must be an integer >= 1, got {strip_every!r}")

    if ax is None:
        from matplotlib.figure import Figure
        fig = Figure(figsize=(8.0, 4.0), layout="constrained")
        ax = fig.add_subplot()
    mm = 1e3
    r, c, e = wing.r * mm, wing.c * mm, wing.e * mm
    sel = np.flatnonzero(c > 0)[::strip_every]
    segs = np.stack([np.column_stack([r[sel], e[sel]]),
                     np.column_stack([r[sel], e[sel] - c[sel]])], axis=1)
    ax.add_collection(LineCollection(segs, colors="0.7", linewidths=0.6, label="strips"))

    if geom is not None:
        for poly, style, label in ((geom.fore, dict(color="tab:blue", lw=0.8, ls=":"), "forewing"),
                                   (geom.hind, dict(color="tab:purple", lw=0.8, ls=":"),
                                    "hindwing")):
            if poly is not None and geom.hind is not None:    # a lone forewing is the outline
                x, y = np.asarray(poly.exterior.coords).T * mm
                ax.plot(y, x, label=label, **style)
        rings = [geom.polygon.exterior, *geom.polygon.interiors]
        for i, ring in enumerate(rings):
            x, y = np.asarray(ring.coords).T * mm
            ax.plot(y, x, color="k", lw=1.2, label="outline" if i == 0 else None)

    big_r = wing.length * mm
    ax.plot([0.0, big_r], [0.0, 0.0], color="k", ls="--", lw=1.0, label="pitching axis (x = 0)")
    on = c > 0
    ax.plot(r[on], (e - c / 4.0)[on], color="tab:green", ls="--", lw=1.0,
            label="quarter chord")
    ax.plot([0.0], [0.0], "o", color="tab:blue", ms=4, label="hinge")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("span r (mm)")
    ax.set_ylabel("chord axis x (mm), leading edge up")
    if title is None:
        title = (f"{wing.name + ': ' if wing.name else ''}R = {big_r:.2f} mm, "
                 f"S = {wing.area * mm**2:.1f} mm$^2$, AR = {wing.aspect_ratio:.2f}, "
                 f"$r_2/R$ = {wing.r2 / wing.length:.3f}, {wing.n_strips} strips")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    if path is not None:
        ax.figure.savefig(path, format=fmt, dpi=150)
    return ax
