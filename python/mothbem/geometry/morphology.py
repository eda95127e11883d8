"""Wing, body and moth: the morphology the blade-element model consumes (docs/model.md section 3).

A :class:`Wing` is one combined (fore + hind) wing discretised into blade-element strips along
the span axis ``y_w`` through the hinge. A :class:`Body` holds the masses, the body length and the
hinge position relative to the centre of mass (COM). A :class:`Moth` pairs them. All SI units.
Outlines (digitised polygons) are turned into strips by :mod:`mothbem.geometry.outline`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem import _core
from mothbem._util.plausibility import check_plausible
from mothbem._util.renamed import deprecated
from mothbem._util.validate import finite_array, finite_scalar, positive_int
from mothbem.conventions.constants import RHO_BODY, G
from mothbem.exceptions import InputError

Array = NDArray[np.float64]


#: The largest strip length the model takes, m: the kernel forms products of up to five
#: lengths (a moment of a force on a strip, ``r^3 c dr`` times a length), and 1e60^5 = 1e300
#: stays below the largest double (1.8e308); larger strips would overflow to inf.
MAX_LENGTH = 1e60


def _check_lengths(arrays: dict[str, Array]) -> None:
    """Refuse strip values above :data:`MAX_LENGTH` in magnitude (named, with the entry)."""
    for name, arr in arrays.items():
        big = np.abs(arr) > MAX_LENGTH
        if big.any():
            k = int(np.argmax(big))
            raise InputError(
                f"{name}[{k}] = {float(arr[k])!r} m is larger than {MAX_LENGTH:g} m in "
                "magnitude: the model's products of lengths would overflow to inf (the strips "
                "are in m)"
            )


class Wing:
    """One combined wing as blade-element strips (docs/model.md section 3).

    Parameters
    ----------
    r : array_like, shape (n_strips,)
        Radius of each strip's centre from the hinge along the span axis, m, increasing.
    c : array_like, shape (n_strips,)
        Chord of each strip (total length of the outline's cross-section), m, >= 0. A zero chord
        (the membrane may start beyond the hinge) contributes nothing.
    e : array_like, shape (n_strips,)
        Distance from the leading edge back to the pitching axis, m (positive when the axis lies
        behind the leading edge).
    dr : float or array_like, optional
        Strip width(s), m. By default inferred from equally spaced ``r`` starting at ``dr/2``
        (docs/model.md's ``r_i = (i + 1/2) dr``).

    Attributes
    ----------
    d : ndarray
        Signed distance of the quarter-chord (``d = e - c/4``) and half-chord (``h = e - c/2``)
        lines from the pitching axis, positive toward the leading edge, m.
    h : ndarray
        Signed distance of the quarter-chord (``d = e - c/4``) and half-chord (``h = e - c/2``)
        lines from the pitching axis, positive toward the leading edge, m.
    """

    __slots__ = ("_r", "_c", "_e", "_dr", "_table", "name")

    def __init__(
        self,
        r: ArrayLike,
        c: ArrayLike,
        e: ArrayLike,
        dr: float | ArrayLike | None = None,
        *,
        name: str | None = None,
    ) -> None:
        r_ = finite_array("r", r, ndim=1, min_len=1)
        c_ = finite_array("c", c, ndim=1, nonnegative=True)
        e_ = finite_array("e", e, ndim=1)
        n = r_.shape[0]
        for label, arr in (("c", c_), ("e", e_)):
            if arr.shape[0] != n:
                raise InputError(f"{label} has {arr.shape[0]} strips but r has {n}")
        if not (r_ > 0).all():
            raise InputError(
                f"r must be > 0 (strip centres beyond the hinge); "
                f"entry {int(np.argmin(r_ > 0))} is {float(r_[np.argmin(r_ > 0)])!r}"
            )
        if n > 1 and not (np.diff(r_) > 0).all():
            raise InputError("r must increase strictly from the hinge to the tip")
        if dr is None:
            width = 2.0 * r_[0] if n == 1 else float(np.mean(np.diff(r_)))
            if n > 1 and not np.allclose(np.diff(r_), width, rtol=1e-6, atol=0.0):
                raise InputError("r is not equally spaced: pass the strip widths as dr=")
            if not math.isclose(float(r_[0]), width / 2.0, rel_tol=1e-6):
                raise InputError(
                    f"r[0] = {float(r_[0])!r} is not half the strip width {width!r}: "
                    "pass the strip widths as dr="
                )
            dr_ = np.full(n, width)
        else:
            dr_ = finite_array("dr", dr, positive=True)
            if dr_.ndim > 1 or (dr_.ndim == 1 and dr_.shape[0] != n):
                raise InputError(
                    f"dr must be one width for all strips or one per strip ({n}, like r), got "
                    f"shape {dr_.shape}"
                )
            dr_ = np.broadcast_to(dr_, (n,)).copy()
        _check_lengths({"r": r_, "c": c_, "e": e_, "dr": dr_})
        if not (c_ * dr_).sum() > 0:
            raise InputError("wing area is zero: every chord c is 0")
        for arr in (r_, c_, e_, dr_):
            arr.setflags(write=False)
        self._r, self._c, self._e, self._dr = r_, c_, e_, dr_
        self._table: _core.StripTable | None = None  # cached: the strip arrays are read-only
        self.name = name
        check_plausible("wing length", float(r_[-1] + dr_[-1] / 2.0), name or "Wing", stacklevel=3)

    def __getstate__(self) -> tuple[Array, Array, Array, Array, str | None]:
        return (self._r, self._c, self._e, self._dr, self.name)

    def __setstate__(self, state: tuple[Array, Array, Array, Array, str | None]) -> None:
        # an unpickled array (e.g. sent to a Dask worker) may be a read-only view of a buffer:
        # own C-contiguous float64 copies, as the kernel's strip table requires
        r, c, e, dr, self.name = state
        self._r, self._c, self._e, self._dr = (
            np.array(a, dtype=np.float64, order="C", copy=True) for a in (r, c, e, dr)
        )
        for arr in (self._r, self._c, self._e, self._dr):
            arr.setflags(write=False)
        self._table = None

    @classmethod
    def from_strips(
        cls,
        r: ArrayLike,
        c: ArrayLike,
        e: ArrayLike,
        dr: float | ArrayLike | None = None,
        *,
        name: str | None = None,
    ) -> Wing:
        """Build a wing from strip radii ``r``, chords ``c`` and LE-to-axis distances ``e`` (m)."""
        return cls(r, c, e, dr, name=name)

    @classmethod
    def rectangle(
        cls,
        length: float,
        chord: float,
        *,
        e: float | None = None,
        n_strips: int = 200,
        name: str | None = None,
    ) -> Wing:
        """A flat rectangular wing of span ``length`` and ``chord`` (m), axis at ``e`` (c/4).

        Raises
        ------
        InputError
            If ``length`` or ``chord`` is not finite and > 0, ``e`` is not finite, or
            ``n_strips`` is not an integer in ``[1, mothbem._core.MAX_STRIPS]`` (checked before
            the strips are allocated).
        """
        n_strips = positive_int("n_strips", n_strips)
        if n_strips > _core.MAX_STRIPS:
            raise InputError(f"n_strips must be <= {_core.MAX_STRIPS}, got {n_strips}")
        length = finite_scalar("length", length, positive=True)
        chord = finite_scalar("chord", chord, positive=True)
        e_ = chord / 4.0 if e is None else finite_scalar("e", e)
        dr = length / n_strips
        r = (np.arange(n_strips) + 0.5) * dr
        return cls(r, np.full(n_strips, chord), np.full(n_strips, e_), name=name)

    @classmethod
    def from_outline(
        cls, xy: Any, n_strips: int = 200, *, name: str | None = None, **kwargs: Any
    ) -> Wing:
        """A wing from one outline: :func:`mothbem.geometry.outline.wing_from_outline`.

        (The outline code needs shapely, imported when this is called.)
        """
        from mothbem.geometry.outline import wing_from_outline

        return wing_from_outline(xy, n_strips, name=name, **kwargs)

    @classmethod
    def from_outlines(
        cls,
        fore: Any,
        hind: Any = None,
        family: str = "hawkmoth",
        n_strips: int = 200,
        hind_angle: float | None = None,
        **kwargs: Any,
    ) -> Wing:
        """A combined wing from fore- and hindwing outlines:
        :func:`mothbem.geometry.outline.wing_from_outlines`."""
        from mothbem.geometry.outline import wing_from_outlines

        return wing_from_outlines(
            fore, hind, family=family, n_strips=n_strips, hind_angle=hind_angle, **kwargs
        )

    # -- strips -------------------------------------------------------------------------------
    @property
    def r(self) -> Array:
        """Strip radii from the hinge, m."""
        return self._r

    @property
    def c(self) -> Array:
        """Strip chords, m."""
        return self._c

    @property
    def e(self) -> Array:
        """Leading-edge-to-pitching-axis distances, m."""
        return self._e

    @property
    def dr(self) -> Array:
        """Strip widths, m."""
        return self._dr

    @property
    def d(self) -> Array:
        """Quarter-chord line from the pitching axis, ``e - c/4``, m."""
        return self._e - self._c / 4.0

    @property
    def h(self) -> Array:
        """Half-chord line from the pitching axis, ``e - c/2``, m."""
        return self._e - self._c / 2.0

    @property
    def n_strips(self) -> int:
        """Number of strips."""
        return int(self._r.shape[0])

    # -- morphometrics (docs/model.md section 3) ---------------------------------------------------
    @property
    def length(self) -> float:
        """Wing length R from hinge to tip, m."""
        return float(self._r[-1] + self._dr[-1] / 2.0)

    @property
    def area(self) -> float:
        """Area S of this one combined wing, ``sum c dr``, m^2."""
        return float(np.sum(self._c * self._dr))

    @property
    def mean_chord(self) -> float:
        """Mean chord ``S / R``, m."""
        return self.area / self.length

    @property
    def aspect_ratio(self) -> float:
        """Aspect ratio of both wings, ``2 R^2 / S`` (consistent with the SI's [39]-[40])."""
        return 2.0 * self.length**2 / self.area

    def radius_of_moment(self, k: int) -> float:
        """Radius of the k-th moment of area, ``(sum c r^k dr / S)^(1/k)``, m (Ellington 1984)."""
        return float((np.sum(self._c * self._r**k * self._dr) / self.area) ** (1.0 / k))

    @property
    def strip_table(self) -> _core.StripTable:
        """The kernel's strip table for this wing (built once, on first use).

        Raises
        ------
        ValueError
            If the kernel refuses the strips (it repeats the checks of the constructor, so
            not for a wing built by it).
        """
        if self._table is None:
            self._table = _core.StripTable(self._r, self._c, self._e, self._dr)
        return self._table

    @property
    def r2(self) -> float:
        """Radius of the second moment of area ``sqrt(sum c r^2 dr / S)``, m.

        The kernel's own value (:attr:`strip_table`), the one its airflow at ``r2`` uses.
        """
        return self.strip_table.r2

    @property
    def r3(self) -> float:
        """Radius of the third moment of area, m."""
        return self.radius_of_moment(3)

    def scaled(self, length: float | None = None, area: float | None = None) -> Wing:
        """This wing's shape at another wing length and/or area (m, m^2).

        Spanwise lengths scale by ``length / R``, chordwise ones by the factor that then gives
        ``area``; the non-dimensional shape (r2/R, c/c_bar profile) is kept.
        """
        sy = 1.0 if length is None else finite_scalar("length", length, positive=True) / self.length
        s_area = self.area * sy if area is None else finite_scalar("area", area, positive=True)
        sx = s_area / (self.area * sy)
        return Wing(self._r * sy, self._c * sx, self._e * sx, self._dr * sy, name=self.name)

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"Wing({label}n_strips={self.n_strips}, R={self.length * 1e3:.2f} mm, "
            f"S={self.area * 1e6:.1f} mm^2, c_bar={self.mean_chord * 1e3:.2f} mm, "
            f"AR={self.aspect_ratio:.3f}, r2/R={self.r2 / self.length:.4f})"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Wing):
            return NotImplemented
        return all(
            np.array_equal(a, b)
            for a, b in (
                (self._r, other._r),
                (self._c, other._c),
                (self._e, other._e),
                (self._dr, other._dr),
            )
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True)
class Body:
    """Masses, body length and hinge position of a moth (docs/model.md section 3).

    Parameters
    ----------
    mass : float
        Total mass ``m_t`` (body and both wings), kg.
    wing_mass : float
        Mass ``m_w`` of one combined (fore + hind) wing, kg; ``mass - 2 wing_mass`` must be > 0.
    length : float
        Body length ``l_b``, head to abdomen tip, m.
    hinge : (float, float)
        Wing hinge relative to the COM in the body-long frame, ``(x_l, z_l)`` (x toward the head,
        z ventral), m.
    inertia : (float, float, float), optional
        Moments of inertia ``(I_xx, I_yy, I_zz)`` of the whole moth (body and wings) about the
        COM, in the body-long frame (x toward the head, z ventral; products of inertia taken as
        zero), kg m^2. Used by the flight dynamics (:func:`mothbem.stability`); when absent
        they are estimated (:func:`mothbem.dynamics.inertia.moth_inertia`) and said so.
    """

    mass: float
    wing_mass: float
    length: float
    hinge: tuple[float, float] = (0.0, 0.0)
    inertia: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", finite_scalar("mass", self.mass, positive=True))
        object.__setattr__(
            self, "wing_mass", finite_scalar("wing_mass", self.wing_mass, nonnegative=True)
        )
        object.__setattr__(self, "length", finite_scalar("length", self.length, positive=True))
        hinge = finite_array("hinge", self.hinge, shape=(2,))
        object.__setattr__(self, "hinge", (float(hinge[0]), float(hinge[1])))
        if self.inertia is not None:
            inertia = finite_array("inertia", self.inertia, shape=(3,), positive=True)
            object.__setattr__(self, "inertia", tuple(float(i) for i in inertia))
        if not self.mass - 2.0 * self.wing_mass > 0:
            raise InputError(
                f"body mass m_t - 2 m_w must be > 0: mass={self.mass!r} kg, "
                f"wing_mass={self.wing_mass!r} kg"
            )

    @property
    def body_mass(self) -> float:
        """Body mass without the wings, ``m_b = m_t - 2 m_w``, kg."""
        return self.mass - 2.0 * self.wing_mass

    def width(self, rho_body: float = RHO_BODY) -> float:
        """Body width from mass and length, ``sqrt(6 m_b / (pi l_b rho_b))`` [47], m.

        Computed by the kernel (``mothbem._core.body_width``), the same function its parasite
        drag uses.

        Raises
        ------
        InputError
            If ``rho_body`` is not finite and > 0.
        """
        rho_body = finite_scalar("rho_body", rho_body, positive=True)
        return _core.body_width(self.body_mass, self.length, rho_body)

    def __repr__(self) -> str:
        return (
            f"Body(mass={self.mass * 1e3:.4g} g, wing_mass={self.wing_mass * 1e3:.4g} g, "
            f"length={self.length * 1e3:.4g} mm, hinge=({self.hinge[0] * 1e3:.3g}, "
            f"{self.hinge[1] * 1e3:.3g}) mm"
            + (
                ""
                if self.inertia is None
                else ", inertia=(" + ", ".join(f"{i:.3g}" for i in self.inertia) + ") kg m^2"
            )
            + ")"
        )


@dataclass(frozen=True)
class Moth:
    """A wing pair (both wings identical, mirrored) on a body.

    Parameters
    ----------
    wing : Wing
        The right wing; the left is its mirror image in the sagittal plane.
    body : Body
        Masses, body length and hinge position.
    name : str, optional
        A label (species code, specimen id).
    meta : dict, optional
        Free-form provenance (sources, notes), carried through I/O.
    """

    wing: Wing
    body: Body
    name: str | None = None
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.wing, Wing):
            raise InputError(f"wing must be a mothbem.Wing, got {type(self.wing).__name__}")
        if not isinstance(self.body, Body):
            raise InputError(f"body must be a mothbem.Body, got {type(self.body).__name__}")

    def weight(self, g: float = G) -> float:
        """Weight ``m_t g``, N."""
        return self.body.mass * g

    @property
    def wing_loading(self) -> float:
        """Wing loading ``W_s = m_t / (2 S)``, kg m^-2 (docs/model.md section 3)."""
        return self.body.mass / (2.0 * self.wing.area)

    def replace(self, **changes: Any) -> Moth:
        """A copy with ``wing``, ``body``, ``name`` or ``meta`` replaced (model configurations)."""
        import dataclasses

        return dataclasses.replace(self, **changes)

    # Deprecated (0.2): the moth files belong to mothbem.io, which builds geometry objects; the
    # geometry does not read or write files. These two forward for one release and are the
    # only imports of mothbem.io in mothbem.geometry (tests/test_layout.py holds them to that).
    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Moth:
        """Deprecated: use :func:`mothbem.read_moth` (removed in the next release)."""
        deprecated("Moth.from_toml(path)", "mothbem.read_moth(path)", "Moth", stacklevel=3)
        from mothbem.io.moth_file import read_moth

        return read_moth(path)

    def to_toml(self, path: str | os.PathLike[str], **kwargs: Any) -> None:
        """Deprecated: use :func:`mothbem.write_moth` (removed in the next release)."""
        deprecated("moth.to_toml(path)", "mothbem.write_moth(moth, path)", "Moth", stacklevel=3)
        from mothbem.io.moth_file import write_moth

        write_moth(self, path, **kwargs)

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return f"Moth({label}{self.wing!r}, {self.body!r})"


__all__ = ["Wing", "Body", "Moth"]
