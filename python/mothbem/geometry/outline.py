"""Wings from digitised outlines: placement, union and strips (docs/model.md section 3).

A morphologist has a wing as two digitised polygons, the forewing and the hindwing outline, each
with a *hinge* landmark (the wing base) and a *tip* landmark (the distal end of the long axis),
in the coordinates of one image. This module turns them into the combined wing of the SI's
section B and cuts that into the blade-element strips of :class:`~mothbem.geometry.morphology.Wing`.

Conventions
-----------
Wing frame (docs/model.md sections 3-4), in which every placed polygon is expressed:

* origin at the hinge; ``y`` along the span axis, which is the pitching axis through the hinge,
  positive toward the tip; ``x`` along the chord, **positive toward the leading edge**. All in m.
* The span axis is perpendicular to the body long axis. The forewing is rotated about its hinge
  so that its long axis (hinge -> tip) lies along +y; the hindwing likewise for
  ``family="hawkmoth"``; for ``family="silkmoth"`` the hindwing keeps its natural (splayed)
  orientation relative to the body as digitised; ``hind_angle=`` sets it explicitly.

Which side is leading (+x)
    The anterior side, toward the head. If the body axis in the image is given
    (``body_axis=``, a vector pointing from the tail toward the head) that decides it. Otherwise
    it is the side of the forewing's long axis that holds the *smaller* part of the forewing's
    area: a moth forewing's long axis runs along its costa (the anterior margin), so almost all of
    the forewing lies behind it. If the two sides are within 10 % of each other a warning says
    the guess is weak. ``flip=True`` mirrors the result (x -> -x) in either case.

Where the hinges go
    ``hinges="coincide"`` (default): each outline is placed with its own hinge at the origin, so
    the two hinges coincide, as the brief for the combined wing asks; the outlines need not share
    an image (only the body-axis direction). ``hinges="anatomical"``: both outlines keep their
    digitised positions relative to each other, and the origin is the SI's single hinge point,
    one third of the way from the rostral (forewing) to the caudal (hindwing) hinge (SI F.2).

Strips
    ``n_strips`` equal strips from ``r = 0`` to the tip ``R = max y`` of the combined outline,
    strip ``i`` at ``r_i = (i + 1/2) dr``. At each ``r_i`` the line ``y = r_i`` is intersected
    with the polygon: the chord ``c`` is the total length of the cross-section (a notched or
    non-convex outline is right), and ``e = x_LE`` is the most-leading (max x) point of the
    cross-section, i.e. the distance from the leading edge back to the pitching axis ``x = 0``.
    Strips outside the outline get ``c = 0`` and ``e = 0``. Any part of the outline behind the
    hinge line (``y < 0``) is not in the strips; more than 1 % of the area there is warned about.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from mothbem._util.validate import finite_array, finite_scalar, positive_int
from mothbem.conventions.units import length_factor
from mothbem.exceptions import GeometryWarning, InputError, OutlineRepairWarning
from mothbem.geometry.morphology import Wing
from mothbem.geometry.outline_csv import declared_point, parse_outline_csv

Array = NDArray[np.float64]


#: Family names accepted for the hindwing rule, and what they mean.
FAMILIES: dict[str, str] = {
    "hawkmoth": "hawkmoth",
    "sphingidae": "hawkmoth",
    "silkmoth": "silkmoth",
    "saturniidae": "silkmoth",
}


#: Default hinge / tip tolerance: the landmark may lie at most this fraction of the long-axis
#: length (hinge to tip) away from the outline.
LANDMARK_TOL = 0.1


#: The implicit closing segment (last point -> first) of an outline that does not repeat its
#: first point is taken as a sign of an open outline when it is this many times longer than the
#: longest digitised segment.
OPEN_GAP_FACTOR = 3.0


def strip_count(n_strips: Any) -> int:
    """``n_strips`` as an integer in ``[1, MAX_STRIPS]`` (the kernel's limit), checked before
    any work: an outline cut into 10^8 strips would take minutes before the kernel refused it.

    Raises
    ------
    InputError
        Naming ``n_strips``.
    """
    from mothbem import _core

    return positive_int("n_strips", n_strips, maximum=_core.MAX_STRIPS)


#: The sizes an outline may have, m (its largest coordinate in magnitude): its area and the
#: strips' moments must neither underflow to 0 nor overflow to inf in double precision (about
#: 1e-308 to 1.8e308), so its size stays within the square roots of those, with margin.
#: (Coordinates tiny against the outline's size, a rotated 0, are fine.)
COORDINATE_RANGE = (1e-150, 1e150)


def _check_magnitudes(pts: Array, k: float, *, where: str, unit: str) -> None:
    """Refuse an outline whose size in m, its largest ``|x| k``, is outside
    :data:`COORDINATE_RANGE` (the point and coordinate named)."""
    lo, hi = COORDINATE_RANGE
    size = np.abs(pts)
    i, j = (int(x) for x in np.unravel_index(int(np.argmax(size)), size.shape))
    big = float(size[i, j])
    if big > 0 and not lo <= big * k <= hi:
        raise InputError(
            f"{where}: the outline's largest coordinate ({'xy'[j]} of point {i}) is "
            f"{float(pts[i, j])!r} {unit} = {float(pts[i, j]) * k!r} m, outside {lo:g} to "
            f"{hi:g} m in magnitude: its area would underflow to 0 or overflow to inf (check "
            "the unit)"
        )


def _ring(xy: ArrayLike, *, where: str, unit: str, implicit_close: bool, k: float = 1.0) -> Array:
    """Validated ring vertices (M, 2), not repeating the first point, in the input unit
    (``k``: that unit in m)."""
    pts = finite_array(f"{where}: outline", xy)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"{where}: outline must be an (N, 2) array of x, y; got shape {pts.shape}")
    _check_magnitudes(pts, k, where=where, unit=unit)
    if pts.shape[0] == 0:
        raise InputError(f"{where}: outline has no points")
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(np.diff(pts, axis=0) != 0.0, axis=1)  # drop repeated consecutive points
    pts = pts[keep]
    explicitly_closed = len(pts) > 1 and np.array_equal(pts[0], pts[-1])
    if explicitly_closed:
        pts = pts[:-1]
    if len(pts) < 3:
        raise InputError(
            f"{where}: outline has {len(pts)} distinct point(s); a polygon needs at least 3"
        )
    spread = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)
    if not spread[0] > 0 or not spread[1] > 1e-9 * spread[0]:
        raise InputError(f"{where}: outline has zero area (all its points lie on one line)")
    if not explicitly_closed and not implicit_close:
        seg = np.hypot(*np.diff(pts, axis=0).T)
        gap = float(np.hypot(*(pts[0] - pts[-1])))
        if gap > OPEN_GAP_FACTOR * float(seg.max()):
            raise InputError(
                f"{where}: outline looks open: its last point {_pt(pts[-1])} is {gap:.4g} "
                f"{unit} from its first {_pt(pts[0])}, {gap / seg.max():.1f} times its longest "
                "digitised segment. Close it by repeating the first point at the end (or pass "
                "implicit_close=True if the straight closing edge is meant)."
            )
    return pts


def _valid_polygon(pts: Array, *, where: str, unit: str, repair: bool) -> Polygon:
    """A valid Polygon from ring vertices, repaired through shapely only if ``repair``."""
    poly = Polygon(pts)
    if poly.is_valid:
        return poly
    reason = shapely.is_valid_reason(poly)
    if not repair:
        raise InputError(
            f"{where}: outline is not a simple polygon: {reason} (coordinates in "
            f"{unit}). Fix the digitisation, or pass repair=True to let shapely "
            "repair it (with a warning)."
        )
    fixed = shapely.make_valid(poly)
    parts = [g for g in shapely.get_parts(fixed) if isinstance(g, Polygon) and g.area > 0]
    if not parts:
        raise InputError(
            f"{where}: outline is not a simple polygon ({reason}) and shapely's repair left no area"
        )
    largest = max(parts, key=lambda g: g.area)
    repaired = Polygon(largest.exterior)  # an outline is one ring: holes are filled
    dropped = sum(g.area for g in parts) - largest.area
    filled = repaired.area - largest.area
    warnings.warn(
        f"{where}: outline was not a simple polygon ({reason}); repaired with "
        f"shapely.make_valid into {len(parts)} piece(s): kept the largest, area "
        f"{repaired.area:.6g} {unit}^2 (dropped {dropped:.3g} {unit}^2 in other pieces, filled "
        f"{filled:.3g} {unit}^2 of holes). Check the digitisation.",
        OutlineRepairWarning,
        stacklevel=4,
    )
    return repaired


def _pt(p: ArrayLike) -> str:
    x, y = np.asarray(p, dtype=float)
    return f"({x:.6g}, {y:.6g})"


def _landmark(name: str, value: Any, *, where: str) -> Array:
    return finite_array(f"{where}: {name}", value, shape=(2,))


class Outline:
    """One digitised wing outline (fore- or hindwing) with its hinge and tip landmarks.

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Vertices of the outline polygon in ``unit``, in order around it (either direction); the
        first point may be repeated at the end. Image coordinates: any rotation, either
        handedness.
    hinge : (float, float)
        Hinge (wing base) and tip (distal end of the long axis) landmarks, in ``unit``.
    tip : (float, float)
        Hinge (wing base) and tip (distal end of the long axis) landmarks, in ``unit``.
    unit : str
        Length unit of ``xy``, ``hinge`` and ``tip``: ``m``, ``cm``, ``mm`` or ``um``.
    name : str, optional
        A label ("forewing", a specimen id).
    source : str, optional
        The file it came from; named in error messages.
    repair : bool
        Repair a self-intersecting outline with ``shapely.make_valid`` (keeping the largest
        piece) and warn (:class:`OutlineRepairWarning`). Default False: raise instead.
    implicit_close : bool
        Accept a long closing edge from the last point back to the first (see Raises).
    landmark_tol : float
        How far, as a fraction of the hinge-tip distance, the hinge and the tip may lie from
        the outline. Default 0.1.

    Raises
    ------
    ValueError
        Naming ``source`` (or ``name``) and the problem: fewer than three distinct points, zero
        area, an open outline (one that does not repeat its first point and whose implicit
        closing edge is over 3 times its longest digitised segment), a self-intersecting
        outline (unless ``repair``), an unknown unit, a hinge or tip far outside the outline,
        a tip at the hinge.

    Notes
    -----
    Everything is stored in m. Immutable.
    """

    __slots__ = ("_xy", "_hinge", "_tip", "_polygon", "name", "source")

    def __init__(
        self,
        xy: ArrayLike,
        hinge: ArrayLike,
        tip: ArrayLike,
        *,
        unit: str = "m",
        name: str | None = None,
        source: str | os.PathLike[str] | None = None,
        repair: bool = False,
        implicit_close: bool = False,
        landmark_tol: float = LANDMARK_TOL,
    ) -> None:
        where = str(source) if source is not None else (name or "outline")
        k = length_factor(unit, where=where)
        pts = _ring(xy, where=where, unit=unit, implicit_close=implicit_close, k=k)
        poly = _valid_polygon(pts, where=where, unit=unit, repair=repair)
        h = _landmark("hinge", hinge, where=where)
        t = _landmark("tip", tip, where=where)
        _check_magnitudes(np.stack([h, t]), k, where=f"{where} (hinge, tip)", unit=unit)
        length = float(np.hypot(*(t - h)))
        if not length > 0:
            raise InputError(f"{where}: tip {_pt(t)} coincides with the hinge {_pt(h)}")
        tol = finite_scalar(f"{where}: landmark_tol", landmark_tol, positive=True)
        for label, p in (("hinge", h), ("tip", t)):
            dist = poly.distance(Point(p))
            if dist > tol * length:
                raise InputError(
                    f"{where}: {label} {_pt(p)} {unit} lies {dist:.4g} {unit} outside the "
                    f"outline, more than landmark_tol={tol:g} of the hinge-tip distance "
                    f"{length:.4g} {unit}; a wing whose blade starts on a stalk (a petiolate "
                    f"hindwing) has its hinge that far off the blade: raise landmark_tol (to "
                    f"{1.1 * dist / length:.2g} or more), else check that the landmarks come "
                    "from the outline's image"
                )
        self._init(
            np.asarray(poly.exterior.coords)[:-1] * k,
            h * k,
            t * k,
            name,
            None if source is None else str(source),
        )

    def _init(
        self, xy: Array, hinge: Array, tip: Array, name: str | None, source: str | None
    ) -> None:
        for arr in (xy, hinge, tip):
            arr.setflags(write=False)
        self._xy, self._hinge, self._tip = xy, hinge, tip
        self._polygon = Polygon(xy)
        self.name, self.source = name, source

    @classmethod
    def _trusted(
        cls, xy: Array, hinge: Array, tip: Array, name: str | None, source: str | None
    ) -> Outline:
        out = cls.__new__(cls)
        out._init(
            np.array(xy, dtype=float),
            np.array(hinge, dtype=float),
            np.array(tip, dtype=float),
            name,
            source,
        )
        return out

    # -- readers ------------------------------------------------------------------------------
    @classmethod
    def from_csv(
        cls,
        path: str | os.PathLike[str],
        unit: str | None = None,
        hinge: ArrayLike | None = None,
        tip: ArrayLike | None = None,
        *,
        name: str | None = None,
        **kwargs: Any,
    ) -> Outline:
        """Read an outline from a CSV file of ``x, y`` rows.

        Parameters
        ----------
        path : path-like
            The file. Rows ``x, y`` (comma, semicolon or whitespace separated); an optional
            header row (``x,y`` or ``x,y,unit``); an optional third column ``unit`` (the same in
            every row); comment lines ``# key: value`` may declare ``unit``, ``hinge``
            (``x, y``), ``tip`` and ``name``.
        unit : str, optional
            Length unit of the file (``m``, ``cm``, ``mm``, ``um``). Required unless the file
            declares it; if both do they must agree.
        hinge : (float, float), optional
            Landmarks in the file's unit. Required unless the file declares them.
        tip : (float, float), optional
            Landmarks in the file's unit. Required unless the file declares them.
        name : str, optional
            Label; defaults to the file's ``# name:`` or its stem.
        **kwargs
            ``repair``, ``implicit_close``, ``landmark_tol`` as for :class:`Outline`.

        Raises
        ------
        ValueError
            Naming the file (and line): unreadable rows, missing or conflicting unit, missing
            landmarks, and every outline check of :class:`Outline`.
        """
        p = Path(path)
        where = str(p)

        xy, declared = parse_outline_csv(p)
        file_unit = declared.get("unit")
        if file_unit and unit and file_unit != unit:
            raise InputError(
                f"{where}: the file declares unit {file_unit!r} but unit={unit!r} was given"
            )
        use_unit = unit or file_unit
        if not use_unit:
            raise InputError(
                f"{where}: the length unit is missing: pass unit= (m, cm, mm, um) "
                "or declare it in the file ('# unit: mm' or a unit column)"
            )
        length_factor(use_unit, where=where)
        marks = {}
        for key, given in (("hinge", hinge), ("tip", tip)):
            marks[key] = given if given is not None else declared_point(declared, key, where)
        label = name or declared.get("name") or p.stem
        return cls(
            xy, marks["hinge"], marks["tip"], unit=use_unit, name=label, source=where, **kwargs
        )

    @classmethod
    def from_json(
        cls, path: str | os.PathLike[str], *, unit: str | None = None, **kwargs: Any
    ) -> Outline:
        """Read an outline from a JSON object ``{"unit", "hinge", "tip", "xy"[, "name"]}``.

        ``xy`` is a list of ``[x, y]`` pairs; ``unit`` may instead be passed as an argument (if
        both are given they must agree). Errors name the file and the key.

        Raises
        ------
        FileFormatError
            The file cannot be read or is not valid JSON.
        InputError
            A key is missing or of the wrong type, or the units disagree (the message names the
            file and the key).
        """
        p = Path(path)
        where = str(p)
        from mothbem._util.files import read_text

        text = read_text(p, "outline")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"{where}: not valid JSON: {exc}") from None
        if not isinstance(data, dict):
            raise InputError(f"{where}: expected a JSON object with keys unit, hinge, tip, xy")
        unknown = set(data) - {"unit", "hinge", "tip", "xy", "name"}
        if unknown:
            raise InputError(f"{where}: unknown key(s) {sorted(unknown)}")
        for key in ("hinge", "tip", "xy"):
            if key not in data:
                raise InputError(f"{where}: missing key {key!r}")
        if unit and data.get("unit") and data["unit"] != unit:
            raise InputError(
                f"{where}: the file declares unit {data['unit']!r} but unit={unit!r} was given"
            )
        use_unit = unit or data.get("unit")
        if not use_unit:
            raise InputError(f"{where}: the length unit is missing: key 'unit' or unit=")
        return cls(
            data["xy"],
            data["hinge"],
            data["tip"],
            unit=use_unit,
            name=data.get("name") or p.stem,
            source=where,
            **kwargs,
        )

    @classmethod
    def from_image(
        cls,
        path: str | os.PathLike[str],
        *,
        scale: float | None = None,
        hinge: ArrayLike,
        tip: ArrayLike,
        **kwargs: Any,
    ) -> Outline:
        """Trace the wing in a photograph or scan (needs scikit-image: the ``[images]`` extra).

        Parameters
        ----------
        path : path-like
            The image: a wing on a contrasting, even background.
        scale : float, optional
            Pixels per millimetre (or give ``scale_bar=`` and ``scale_bar_length=``).
        hinge : (float, float)
            The hinge in pixels (column, row).
        tip : (float, float)
            The tip in pixels (column, row).
        **kwargs
            ``scale_bar``, ``scale_bar_length``, ``area_tol``, ``sigma``, ``min_area``, ``name``
            and the :class:`Outline` checks, as for
            :func:`mothbem.geometry.image.read_wing_image`, which also traces two wings in one
            image and draws the contour over the image (``.figure()``).

        Returns
        -------
        Outline
            In the image's axes, stored in m; ``Wing.from_outlines(fore, hind)`` takes it.
        """
        from mothbem.geometry.tracing import TRACE_KEYWORDS, trace_image

        trace_kw = {k: kwargs.pop(k) for k in TRACE_KEYWORDS if k in kwargs}
        name = kwargs.pop("name", "forewing")
        traced = trace_image(path, hinge=hinge, tip=tip, scale=scale, **trace_kw)
        k = traced.scale
        return cls(
            traced.contours[0] / k,
            traced.hinges[0] / k,
            traced.tips[0] / k,
            unit="mm",
            name=name,
            source=traced.source,
            **kwargs,
        )

    # -- properties ---------------------------------------------------------------------------
    @property
    def xy(self) -> Array:
        """Outline vertices (N, 2), m (first point not repeated)."""
        return self._xy

    @property
    def hinge(self) -> Array:
        """Hinge landmark, m."""
        return self._hinge

    @property
    def tip(self) -> Array:
        """Tip landmark, m."""
        return self._tip

    @property
    def polygon(self) -> Polygon:
        """The outline as a shapely Polygon, m."""
        return self._polygon

    @property
    def area(self) -> float:
        """Area of the outline, m^2."""
        return float(self._polygon.area)

    @property
    def length(self) -> float:
        """Long-axis length, hinge to tip, m."""
        return float(np.hypot(*(self._tip - self._hinge)))

    @property
    def long_axis(self) -> Array:
        """Unit vector of the long axis, hinge -> tip (image coordinates)."""
        return (self._tip - self._hinge) / self.length

    def rotated(self, angle: float) -> Outline:
        """This outline rotated about its hinge by ``angle`` (rad, counter-clockwise in x, y)."""
        a = finite_scalar("angle", angle)
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        h = self._hinge
        return Outline._trusted(
            (self._xy - h) @ rot.T + h, h, (self._tip - h) @ rot.T + h, self.name, self.source
        )

    def rotated_to(self, direction: ArrayLike) -> Outline:
        """This outline rotated about its hinge so that its long axis points along ``direction``.

        Raises
        ------
        InputError
            The direction is zero or not a finite 2-vector.
        """
        d = finite_array("direction", direction, shape=(2,))
        if not np.hypot(*d) > 0:
            raise InputError("direction must be a non-zero vector")
        return self.rotated(_angle_between(self.long_axis, d))

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"Outline({label}{len(self._xy)} points, length={self.length * 1e3:.3f} mm, "
            f"area={self.area * 1e6:.2f} mm^2)"
        )


def _rot(angle: float) -> Array:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _angle_between(u: Array, d: Array) -> float:
    """Signed angle (rad) that rotates direction ``u`` onto direction ``d``."""
    return math.atan2(u[0] * d[1] - u[1] * d[0], float(u @ d))


def _anterior_by_area(outline: Outline) -> tuple[Array, float]:
    """The perpendicular to the long axis on the side holding less of the outline's area.

    Returns the unit vector and the fraction of the area on that side.
    """
    u = outline.long_axis
    p = np.array([-u[1], u[0]])
    rel = outline.xy - outline.hinge
    local = Polygon(np.column_stack([rel @ p, rel @ u]))
    big = 10.0 * (outline.length + float(np.abs(rel).max()))
    plus = local.intersection(shapely.box(0.0, -big, big, big)).area
    frac_plus = plus / local.area
    return (p, frac_plus) if frac_plus <= 0.5 else (-p, 1.0 - frac_plus)


def _wing_axes(fore: Outline, body_axis: ArrayLike | None, flip: bool) -> tuple[Array, Array]:
    """Anterior unit vector ``a`` (+x) and span unit vector ``s`` (+y) in image coordinates."""
    a_geo, frac = _anterior_by_area(fore)
    where = fore.source or fore.name or "forewing"
    if body_axis is None:
        s = fore.long_axis
        a = a_geo
        if frac > 0.45:
            warnings.warn(
                f"{where}: the forewing's area is split {frac:.0%} / {1 - frac:.0%} about its "
                "long axis, so which side is leading is a weak guess; pass body_axis= (tail to "
                "head) or check the plot and use flip=",
                GeometryWarning,
                stacklevel=4,
            )
    else:
        b = finite_array("body_axis", body_axis, shape=(2,))
        nb = float(np.hypot(*b))
        if not nb > 0:
            raise InputError("body_axis must be a non-zero vector (tail -> head)")
        a = b / nb
        perp = np.array([-a[1], a[0]])
        side = float(fore.long_axis @ perp)
        if abs(side) < 1e-6:
            raise InputError(
                f"{where}: the forewing's long axis is parallel to the body axis; "
                "cannot tell which side the span axis is on"
            )
        s = perp if side > 0 else -perp
        if float(a @ a_geo) < 0 and frac < 0.3:
            warnings.warn(
                f"{where}: {1 - frac:.0%} of the forewing lies anterior of its long axis with "
                f"body_axis={_pt(b)}: is the body axis reversed (it points tail -> head)?",
                GeometryWarning,
                stacklevel=4,
            )
    if flip:
        a = -a
    return a, s


def _place(
    outline: Outline, a: Array, s: Array, origin: Array, target: Array | None
) -> tuple[Polygon, Array, Array]:
    """Outline in the wing frame: (x, y) = ((q - h) . a, (q - h) . s), rotated about its hinge so
    its long axis points along ``target`` (frame coordinates; None: not rotated), then shifted by
    the hinge's own frame position relative to ``origin``. Returns the polygon, its hinge and
    its tip in the frame."""
    frame = np.array([a, s])
    rel = (outline.xy - outline.hinge) @ frame.T
    tip = (outline.tip - outline.hinge) @ frame.T
    if target is not None:
        rot = _rot(_angle_between(tip / np.hypot(*tip), target))
        rel = rel @ rot.T
        tip = tip @ rot.T
    shift = (outline.hinge - origin) @ frame.T
    return Polygon(rel + shift), shift, tip + shift


def strips_from_polygon(
    polygon: BaseGeometry, n_strips: int = 200
) -> tuple[Array, Array, Array, float]:
    """Cut a wing-frame polygon into equal spanwise strips (docs/model.md section 3).

    Parameters
    ----------
    polygon : shapely Polygon or MultiPolygon
        The wing in the wing frame: hinge at (0, 0), y along the span, x toward the leading
        edge, m.
    n_strips : int
        Number of strips from r = 0 to the tip R = max y.

    Returns
    -------
    r : ndarray, shape (n_strips,)
        Strip centres ``(i + 1/2) dr``, m.
    c : ndarray
        Chord: total length of the polygon's cross-section at ``y = r``, m (0 outside).
    e : ndarray
        Leading edge (max x of the cross-section) to pitching axis ``x = 0``, m (0 where c = 0).
    dr : float
        Strip width ``R / n_strips``, m.

    Raises
    ------
    InputError
        ``polygon`` is not a shapely Polygon or is not valid, the outline lies wholly behind the
        hinge line, or ``n_strips`` is not a positive integer.
    """
    n = strip_count(n_strips)
    if not isinstance(polygon, BaseGeometry) or polygon.geom_type not in (
        "Polygon",
        "MultiPolygon",
    ):
        raise InputError(f"polygon must be a shapely Polygon, got {type(polygon).__name__}")
    if polygon.is_empty or not polygon.is_valid:
        raise InputError(
            "polygon is empty or invalid: "
            f"{'empty' if polygon.is_empty else shapely.is_valid_reason(polygon)}"
        )
    minx, _, maxx, big_r = polygon.bounds
    if not big_r > 0:
        raise InputError(f"the outline lies behind the hinge line (max y = {big_r!r} m): no span")
    dr = big_r / n
    r = (np.arange(n) + 0.5) * dr
    pad = (maxx - minx) + 1.0
    ends = np.empty((n, 2, 2))
    ends[:, 0, 0], ends[:, 1, 0] = minx - pad, maxx + pad
    ends[:, :, 1] = r[:, None]
    shapely.prepare(polygon)
    cuts = shapely.intersection(shapely.linestrings(ends), polygon)
    parts, idx = shapely.get_parts(cuts, return_index=True)
    plen = shapely.length(parts)
    lines = plen > 0  # ignore isolated points (tangent at a vertex)
    c = np.bincount(idx[lines], weights=plen[lines], minlength=n).astype(float)
    x_le = np.full(n, -np.inf)
    np.maximum.at(x_le, idx[lines], shapely.bounds(parts[lines])[:, 2])
    e = np.where(c > 0, x_le, 0.0)
    return r, c, e, dr


@dataclass(frozen=True)
class WingGeometry:
    """A combined wing's polygons and its strips, for plotting and for writing back.

    Attributes
    ----------
    polygon : shapely Polygon
        The combined wing in the wing frame (hinge at origin, y span, x toward the LE), m.
    wing : Wing
        Its strips.
    fore : shapely Polygon or None
        The placed fore- and hindwing (wing frame, m); None when built from one polygon.
    hind : shapely Polygon or None
        The placed fore- and hindwing (wing frame, m); None when built from one polygon.
    family : str or None
        ``"hawkmoth"`` or ``"silkmoth"`` (None for a single polygon).
    hind_angle : float or None
        Angle of the placed hindwing's long axis from the span axis +y, positive toward the
        trailing edge (-x), rad.
    area_behind_hinge : float
        Area of the outline at y < 0, not represented by the strips, m^2.
    outlines : tuple of Outline
        The source outlines (fore, hind), empty for a single wing-frame polygon.
    settings : dict
        The placement arguments as given (``family``, ``hind_angle``, ``body_axis``, ``flip``,
        ``hinges``, ``n_strips``), so the geometry can be written and rebuilt exactly.
    """

    polygon: Polygon
    wing: Wing
    fore: Polygon | None = None
    hind: Polygon | None = None
    family: str | None = None
    hind_angle: float | None = None
    area_behind_hinge: float = 0.0
    outlines: tuple[Outline, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict, compare=False)


def _geometry(
    polygon: Polygon, n_strips: int, name: str | None, where: str, **extra: Any
) -> WingGeometry:
    r, c, e, dr = strips_from_polygon(polygon, n_strips)
    minx, miny, maxx, _ = polygon.bounds
    behind = (
        float(polygon.intersection(shapely.box(minx - 1.0, miny - 1.0, maxx + 1.0, 0.0)).area)
        if miny < 0
        else 0.0
    )
    if behind > 0.01 * polygon.area:
        warnings.warn(
            f"{where}: {behind / polygon.area:.1%} of the wing's area lies behind the "
            "hinge line (y < 0) and is not in the strips",
            GeometryWarning,
            stacklevel=3,
        )
    return WingGeometry(
        polygon=polygon, wing=Wing(r, c, e, dr, name=name), area_behind_hinge=behind, **extra
    )


def geometry_from_outline(
    xy: ArrayLike | Polygon | Outline,
    n_strips: int = 200,
    *,
    name: str | None = None,
    body_axis: ArrayLike | None = None,
    flip: bool = False,
    repair: bool = False,
    implicit_close: bool = False,
) -> WingGeometry:
    """One outline as a wing, with its polygon (see :func:`wing_from_outline`).

    Raises
    ------
    InputError
        The outline is not a valid polygon in the wing frame, or ``body_axis``/``flip`` are given
        with an array or polygon (they apply to an Outline).
    """
    strip_count(n_strips)  # before any work
    if isinstance(xy, Outline):
        a, s = _wing_axes(xy, body_axis, flip)
        placed, _, _ = _place(xy, a, s, xy.hinge, np.array([0.0, 1.0]))
        where = xy.source or xy.name or "outline"
        return _geometry(
            placed,
            n_strips,
            name or xy.name,
            where,
            fore=placed,
            outlines=(xy,),
            settings={"n_strips": n_strips, "body_axis": body_axis, "flip": flip},
        )
    if body_axis is not None or flip:
        raise InputError(
            "body_axis= and flip= apply to an Outline; an array or polygon is "
            "already in the wing frame"
        )
    where = name or "outline"
    poly: Polygon | None = None
    if isinstance(xy, Polygon):
        if xy.interiors:  # holes: used as it is, so it must be valid
            if not xy.is_valid:
                raise InputError(f"{where}: polygon is invalid: {shapely.is_valid_reason(xy)}")
            poly = xy
        else:
            xy = np.asarray(xy.exterior.coords)
    if poly is None:
        ring = _ring(xy, where=where, unit="m", implicit_close=implicit_close)
        poly = _valid_polygon(ring, where=where, unit="m", repair=repair)
    big_r = poly.bounds[3]
    dist = poly.distance(Point(0.0, 0.0))
    if big_r > 0 and dist > LANDMARK_TOL * big_r:
        raise InputError(
            f"{where}: the hinge (0, 0) lies {dist:.4g} m outside the outline, "
            f"more than {LANDMARK_TOL:g} of its span {big_r:.4g} m: is the outline "
            "in the wing frame (hinge at the origin, m)?"
        )
    return _geometry(poly, n_strips, name, where, settings={"n_strips": n_strips})


def wing_from_outline(
    xy: ArrayLike | Polygon | Outline,
    n_strips: int = 200,
    *,
    name: str | None = None,
    **kwargs: Any,
) -> Wing:
    """A wing from one outline already in the wing frame.

    Parameters
    ----------
    xy : array_like (N, 2), shapely Polygon, or Outline
        Outline in the wing frame: hinge at (0, 0), y along the span, x toward the leading
        edge, m. An :class:`Outline` (image coordinates) is placed instead by the long-axis
        rule (long axis along +y, leading side as in the module notes).
    n_strips : int
        Number of strips (default 200).
    name : str, optional
        The wing's label.
    **kwargs
        ``repair``, ``implicit_close`` (arrays); ``body_axis``, ``flip`` (Outline).

    Returns
    -------
    Wing
        Strips as described in the module notes.

    Raises
    ------
    ValueError
        For an invalid outline (see :class:`Outline`), a hinge far from it, no span.
    """
    return geometry_from_outline(xy, n_strips, name=name, **kwargs).wing


def _check_pair(
    fore: Outline,
    hind: Outline | None,
    family: str,
    hinges: str,
    n_strips: int,
    hind_angle: float | None,
) -> tuple[str, float | None]:
    """The arguments of :func:`geometry_from_outlines`, checked: the family's canonical name and
    the given hindwing angle (rad) or None."""
    if not isinstance(fore, Outline) or not (hind is None or isinstance(hind, Outline)):
        raise InputError(
            "fore and hind must be mothbem.Outline objects "
            "(Outline(xy, hinge, tip, unit=...) or Outline.from_csv)"
        )
    fam = FAMILIES.get(str(family).strip().lower())
    if fam is None:
        raise InputError(f"family must be 'hawkmoth' or 'silkmoth', got {family!r}")
    if hinges not in ("coincide", "anatomical"):
        raise InputError(f"hinges must be 'coincide' or 'anatomical', got {hinges!r}")
    strip_count(n_strips)
    return fam, None if hind_angle is None else finite_scalar("hind_angle", hind_angle)


def _pair_label(fore: Outline, hind: Outline | None) -> str:
    """What to call the outlines in messages: their sources (files) or names."""
    return ", ".join(
        o.source or o.name or label
        for o, label in ((fore, "forewing"), (hind, "hindwing"))
        if o is not None
    )


def _hind_target(
    psi_given: float | None, fam: str, body_axis: ArrayLike | None, where: str
) -> Array | None:
    """Direction (wing frame) the hindwing's long axis is turned to: at ``psi_given`` from the
    span axis, along it (hawkmoth), or None, its natural angle (silkmoth; needs a body axis)."""
    if psi_given is not None:
        return np.array([-math.sin(psi_given), math.cos(psi_given)])
    if fam == "hawkmoth":
        return np.array([0.0, 1.0])
    if body_axis is None:
        raise InputError(
            f"{where}: a silkmoth's hindwing keeps its natural angle to the "
            "body, so body_axis= (tail -> head, in the outlines' coordinates) "
            "or hind_angle= is needed"
        )
    return None


def _union(fore_p: Polygon, hind_p: Polygon, where: str) -> Polygon:
    """The placed fore- and hindwing as one polygon; they must overlap (the gap is given)."""
    if not fore_p.intersects(hind_p):
        gap = fore_p.distance(hind_p)
        raise InputError(
            f"{where}: fore- and hindwing do not touch after placement (gap "
            f"{gap * 1e3:.4g} mm): check the hinge landmarks and the hindwing "
            "angle"
        )
    # GEOS may add zero-area debris (a degenerate line) where the outlines meet at the hinge:
    # keep the polygonal part, which is the whole area
    pieces = [
        g
        for g in shapely.get_parts(shapely.union(fore_p, hind_p))
        if isinstance(g, Polygon) and g.area > 0
    ]
    if len(pieces) != 1:
        raise InputError(
            f"{where}: fore- and hindwing only touch (at a point or along a "
            "line) after placement; their union is not one wing"
        )
    return pieces[0]


def geometry_from_outlines(
    fore: Outline,
    hind: Outline | None = None,
    *,
    family: str = "hawkmoth",
    n_strips: int = 200,
    hind_angle: float | None = None,
    body_axis: ArrayLike | None = None,
    flip: bool = False,
    hinges: Literal["coincide", "anatomical"] = "coincide",
    name: str | None = None,
    where: str | None = None,
) -> WingGeometry:
    """The combined fore + hind wing of SI section B, with its polygons and strips.

    Parameters
    ----------
    fore : Outline
        Forewing and hindwing outlines, in one image's coordinates (at least with the same
        body-axis direction). ``hind=None`` makes a wing of the forewing alone.
    hind : Outline
        Forewing and hindwing outlines, in one image's coordinates (at least with the same
        body-axis direction). ``hind=None`` makes a wing of the forewing alone.
    family : {"hawkmoth", "silkmoth"}
        Hindwing rule: rotated so its long axis is perpendicular to the body (hawkmoth, also
        "Sphingidae"), or kept in its natural, splayed orientation (silkmoth, "Saturniidae");
        the latter needs ``body_axis`` or ``hind_angle``.
    n_strips : int
        Number of strips (default 200).
    hind_angle : float, optional
        Override: the hindwing's long axis at this angle from the span axis, positive toward
        the trailing edge (rad).
    body_axis : (float, float), optional
        Body long axis in the outlines' coordinates, pointing tail -> head. It fixes both the
        span axis (perpendicular to it, on the forewing's side) and the leading side (toward the
        head). Without it the span axis is the forewing's long axis and the leading side is
        guessed from the forewing's area (module notes).
    flip : bool
        Mirror the result (x -> -x): the other side is leading.
    hinges : {"coincide", "anatomical"}
        Where the hinges go (module notes). Default both at the origin.
    name : str, optional
        The wing's label.
    where : str, optional
        What to call the pair in errors and warnings; by default their sources (files).

    Returns
    -------
    WingGeometry

    Raises
    ------
    InputError
        Not Outline objects, an unknown family or ``hinges``, a silkmoth without ``body_axis``
        or ``hind_angle``, fore- and hindwing that don't overlap after placement (the gap is
        given) or only touch, n_strips < 1, a zero or reversed-looking ``body_axis``.
    """
    fam, psi_given = _check_pair(fore, hind, family, hinges, n_strips, hind_angle)
    settings = {
        "family": fam,
        "hind_angle": psi_given,
        "body_axis": body_axis,
        "flip": flip,
        "hinges": hinges,
        "n_strips": n_strips,
    }
    a, s = _wing_axes(fore, body_axis, flip)  # called from here: its warnings' stacklevel
    span = np.array([0.0, 1.0])
    where = _pair_label(fore, hind) if where is None else where
    if hind is None:
        fore_p, _, _ = _place(fore, a, s, fore.hinge, span)
        return _geometry(
            fore_p,
            n_strips,
            name,
            where,
            fore=fore_p,
            family=fam,
            outlines=(fore,),
            settings=settings,
        )
    if hinges == "coincide":
        origin_f, origin_h = fore.hinge, hind.hinge
    else:
        origin_f = origin_h = fore.hinge + (hind.hinge - fore.hinge) / 3.0
    fore_p, _, _ = _place(fore, a, s, origin_f, span)
    hind_p, hinge_h, tip_h = _place(
        hind, a, s, origin_h, _hind_target(psi_given, fam, body_axis, where)
    )
    axis = tip_h - hinge_h
    return _geometry(
        _union(fore_p, hind_p, where),
        n_strips,
        name,
        where,
        fore=fore_p,
        hind=hind_p,
        family=fam,
        hind_angle=math.atan2(-axis[0], axis[1]) + 0.0,  # no -0.0
        outlines=(fore, hind),
        settings=settings,
    )


def wing_from_outlines(
    fore: Outline,
    hind: Outline | None = None,
    family: str = "hawkmoth",
    n_strips: int = 200,
    hind_angle: float | None = None,
    **kwargs: Any,
) -> Wing:
    """The combined wing's strips (SI section B); see :func:`geometry_from_outlines`."""
    return geometry_from_outlines(
        fore, hind, family=family, n_strips=n_strips, hind_angle=hind_angle, **kwargs
    ).wing


def scale_to(wing: Wing, length: float | None = None, area: float | None = None) -> Wing:
    """``wing``'s shape at wing length ``length`` (m) and/or area ``area`` (m^2).

    Spanwise lengths scale by ``length / R``, chordwise ones (c, e) so the area comes out; the
    non-dimensional shape (c/c_bar over r/R, e/c, r2/R) is kept. Same as :meth:`Wing.scaled`.
    """
    return wing.scaled(length=length, area=area)


def with_shape_of(wing: Wing, other: Wing) -> Wing:
    """``other``'s non-dimensional shape at ``wing``'s own size (R and S).

    The result has ``wing.length`` and ``wing.area``, and ``other``'s strips (count, chord
    profile c/c_bar over r/R, pitching-axis position e/c, r2/R, r3/R), for the SI's
    configuration studies that apportion effects to shape and to size (docs/model.md section 10).

    Raises
    ------
    InputError
        Either wing is not a Wing.
    """
    for label, w in (("wing", wing), ("other", other)):
        if not isinstance(w, Wing):
            raise InputError(f"{label} must be a mothbem.Wing, got {type(w).__name__}")
    s = other.scaled(length=wing.length, area=wing.area)
    name = (
        None
        if not (other.name or wing.name)
        else f"{other.name or 'other'} shape at {wing.name or 'wing'} size"
    )
    return Wing(s.r, s.c, s.e, s.dr, name=name)


__all__ = [
    "OutlineRepairWarning",
    "Outline",
    "strips_from_polygon",
    "WingGeometry",
    "geometry_from_outline",
    "wing_from_outline",
    "geometry_from_outlines",
    "wing_from_outlines",
    "scale_to",
    "with_shape_of",
]
