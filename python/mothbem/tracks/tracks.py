"""Landmark tracks in one frame of reference: :class:`LandmarkTracks` and
:func:`tracks_from_arrays` (roles, gap filling by linear interpolation up to ``max_gap``
frames, plumb line or gravity, wind)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem._util.text import frames_text
from mothbem._util.validate import finite_array, finite_scalar, positive_int
from mothbem.conventions.units import length_factor
from mothbem.exceptions import InputError
from mothbem.tracks.smoothing import moving_average, moving_average_weights

Array = NDArray[np.float64]


#: All roles, in the order used for reports.
ROLES: tuple[str, ...] = (
    "head",
    "thorax",
    "abdomen",
    "hinge_left",
    "hinge_right",
    "wingtip",
    "trailing_edge",
)


#: Roles that must be mapped.
REQUIRED_ROLES: tuple[str, ...] = ("head", "thorax", "hinge_right", "wingtip", "trailing_edge")


#: Smallest span of the plumb points, m: closer points count as coincident.
MIN_PLUMB_SPAN = 5e-3


@dataclass(frozen=True, eq=False)
class LandmarkTracks:
    """Interpolated 3-D tracks of the moth's landmarks, in metres, in the file's frame.

    Attributes
    ----------
    source : str
        The file (or a label) the tracks came from; used in every error message.
    fps : float
        Frame rate, Hz.
    frames : (N,) ndarray of int
        The file's frame number of each row kept (time ``t = frames / fps``).
    positions : dict of role -> (N, 3) ndarray
        Landmark positions, m, with undigitised frames linearly interpolated.
    digitised : dict of role -> (N,) ndarray of bool
        Whether each frame of each landmark was digitised (False: interpolated).
    gravity : (3,) ndarray
        Unit vector along gravity (down) in the file's frame.
    wind : (3,) ndarray
        Velocity of the air in the file's frame, m/s.
    names : dict of role -> str
        The file's landmark name of each role.
    plumb : (k, 3) ndarray or None
        Mean positions of the plumb points (m), top first, if a plumb line was given.
    unit : str
        The file's length unit.
    """

    source: str
    fps: float
    frames: NDArray[np.int64]
    positions: Mapping[str, Array]
    digitised: Mapping[str, NDArray[np.bool_]]
    gravity: Array
    wind: Array
    names: Mapping[str, str]
    plumb: Array | None = None
    unit: str = "m"

    @property
    def n_frames(self) -> int:
        """Number of frames N."""
        return int(self.frames.shape[0])

    @property
    def t(self) -> Array:
        """Time of each frame, ``frames / fps``, s."""
        return self.frames / self.fps

    @property
    def roles(self) -> tuple[str, ...]:
        """The roles present."""
        return tuple(r for r in ROLES if r in self.positions)

    def smoothed(self, window: int = 10) -> LandmarkTracks:
        """The tracks smoothed by :func:`moving_average` of ``window`` frames, without the first
        and last ``window // 2`` frames (where the window does not fit)."""
        h = (moving_average_weights(window).size - 1) // 2
        if self.n_frames <= 2 * h:
            raise InputError(
                f"{self.source}: {self.n_frames} frames are too few for a "
                f"{window}-frame moving average"
            )
        sl = slice(h, self.n_frames - h)
        return LandmarkTracks(
            source=self.source,
            fps=self.fps,
            frames=self.frames[sl],
            positions={r: moving_average(p, window)[sl] for r, p in self.positions.items()},
            digitised={r: d[sl] for r, d in self.digitised.items()},
            gravity=self.gravity,
            wind=self.wind,
            names=self.names,
            plumb=self.plumb,
            unit=self.unit,
        )

    def interpolated_fraction(self, role: str) -> float:
        """Fraction of frames of ``role`` that were interpolated."""
        return float(1.0 - np.mean(self.digitised[role]))

    def __repr__(self) -> str:
        interp = max((self.interpolated_fraction(r) for r in self.roles), default=0.0)
        grav = "plumb line" if self.plumb is not None else "given"
        return (
            f"LandmarkTracks({self.source!r}, {self.n_frames} frames "
            f"{int(self.frames[0])}-{int(self.frames[-1])} at {self.fps:g} fps, "
            f"roles={list(self.roles)}, gravity {grav}, wind={np.round(self.wind, 3).tolist()}"
            f" m/s, max interpolated {100 * interp:.1f} %)"
        )


def landmark_names(columns: Mapping[str, str | Sequence[str]]) -> list[str]:
    out: list[str] = []
    for v in columns.values():
        if isinstance(v, str):
            out.append(v)
        else:
            out.extend(str(x) for x in v)
    return out


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the True runs of ``mask`` (stop exclusive)."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def tracks_from_arrays(
    landmarks: Mapping[str, ArrayLike],
    columns: Mapping[str, str | Sequence[str]],
    *,
    fps: float,
    unit: str = "mm",
    wind: ArrayLike,
    gravity: ArrayLike | None = None,
    source: str = "<arrays>",
    max_gap: int = 3,
    frames: ArrayLike | None = None,
    min_plumb_span: float = MIN_PLUMB_SPAN,
) -> LandmarkTracks:
    """Build :class:`LandmarkTracks` from arrays (name -> (N, 3) in ``unit``, NaN = missing).

    The checks, trimming and interpolation of :func:`read_landmarks`; ``source`` labels errors.
    ``frames`` are the frame numbers of the rows (default 0, 1, ...).
    """
    fps = finite_scalar("fps", fps, positive=True)
    max_gap = positive_int("max_gap", max_gap, minimum=0)
    scale = length_factor(unit, where=f"{source}: unit")
    wind_v = finite_array("wind", wind, shape=(3,))
    if not isinstance(columns, Mapping):
        raise InputError(f"{source}: columns must be a mapping of role -> landmark name")
    unknown = sorted(set(columns) - set(ROLES) - {"plumb"})
    if unknown:
        raise InputError(
            f"{source}: unknown role(s) {unknown} in columns; roles are {list(ROLES) + ['plumb']}"
        )
    missing_roles = [r for r in REQUIRED_ROLES if r not in columns]
    if missing_roles:
        raise InputError(
            f"{source}: columns has no landmark for role(s) {missing_roles} "
            f"(required: {list(REQUIRED_ROLES)})"
        )
    has_plumb = "plumb" in columns and columns["plumb"] is not None
    if has_plumb == (gravity is not None):
        raise InputError(
            f"{source}: give exactly one of columns['plumb'] (a plumb line) and "
            "gravity=(gx, gy, gz)"
        )
    for r in ROLES:
        if r in columns and not isinstance(columns[r], str):
            raise InputError(
                f"{source}: columns[{r!r}] must be a landmark name (str), got {columns[r]!r}"
            )
    if columns["wingtip"] == columns["hinge_right"]:
        raise InputError(
            f"{source}: roles 'wingtip' and 'hinge_right' are both mapped to "
            f"landmark {columns['wingtip']!r}; the hinge coincides with the tip in "
            "every frame"
        )
    arrays: dict[str, Array] = {}
    for nm, arr in landmarks.items():
        a = np.asarray(arr, dtype=float)
        if a.ndim != 2 or a.shape[1] != 3:
            raise InputError(f"{source}: landmark {nm!r} must be (N, 3), got {a.shape}")
        arrays[str(nm)] = a
    needed = landmark_names({k: v for k, v in columns.items() if v is not None})
    absent = [nm for nm in needed if nm not in arrays]
    if absent:
        raise InputError(f"{source}: no data for landmark(s) {absent}; have {list(arrays)}")
    n_rows = {arrays[nm].shape[0] for nm in needed}
    if len(n_rows) != 1:
        raise InputError(f"{source}: landmarks have different numbers of frames {sorted(n_rows)}")
    n_all = n_rows.pop()
    fr_all = (
        np.arange(n_all, dtype=np.int64) if frames is None else np.asarray(frames, dtype=np.int64)
    )
    if fr_all.shape != (n_all,):
        raise InputError(f"{source}: frames has shape {fr_all.shape}, expected ({n_all},)")

    # gravity
    plumb_pts: Array | None = None
    if has_plumb:
        pl = columns["plumb"]
        if isinstance(pl, str) or len(pl) < 2:
            raise InputError(
                f"{source}: columns['plumb'] must list two or more landmark names "
                f"along the plumb line, top first; got {pl!r}"
            )
        means = []
        for nm in pl:
            a = arrays[nm]
            ok = np.isfinite(a).all(axis=1)
            if not ok.any():
                raise InputError(f"{source}: plumb landmark {nm!r} is not digitised in any frame")
            means.append(a[ok].mean(axis=0) * scale)
        plumb_pts = np.array(means)
        span = max(float(np.linalg.norm(a - b)) for a in plumb_pts for b in plumb_pts)
        if span < min_plumb_span:
            used = np.flatnonzero(np.isfinite(arrays[pl[0]]).all(axis=1))
            raise InputError(
                f"{source}: plumb points {list(pl)} coincide: they span "
                f"{1e3 * span:.3f} mm (< {1e3 * min_plumb_span:g} mm), so they give "
                f"no direction of gravity (digitised in frames "
                f"{frames_text(fr_all[used].tolist(), 4)})"
            )
        c = plumb_pts - plumb_pts.mean(axis=0)
        g = np.linalg.svd(c)[2][0]
        if g @ (plumb_pts[-1] - plumb_pts[0]) < 0:
            g = -g
    else:
        gv = finite_array("gravity", gravity, shape=(3,))
        ng = float(np.linalg.norm(gv))
        if ng == 0.0:
            raise InputError(f"{source}: gravity must be a non-zero vector, got {gv.tolist()}")
        g = gv / ng

    # trim to the span where every moving landmark has been digitised, check gaps, interpolate
    roles = [r for r in ROLES if r in columns]
    ok = {r: np.isfinite(arrays[columns[r]]).all(axis=1) for r in roles}  # type: ignore[index]
    for r in roles:
        if ok[r].sum() < 2:
            raise InputError(
                f"{source}: landmark {columns[r]!r} (role {r!r}) is digitised in "
                f"{int(ok[r].sum())} frame(s); need at least 2"
            )
    first = max(int(np.argmax(ok[r])) for r in roles)
    last = min(n_all - 1 - int(np.argmax(ok[r][::-1])) for r in roles)
    if last - first + 1 < 3:
        raise InputError(
            f"{source}: the landmarks are digitised together in fewer than 3 frames "
            f"(common span frames {fr_all[min(first, n_all - 1)]}-"
            f"{fr_all[max(last, 0)]})"
        )
    sl = slice(first, last + 1)
    fr = fr_all[sl]
    problems = []
    positions: dict[str, Array] = {}
    digitised: dict[str, NDArray[np.bool_]] = {}
    for r in roles:
        name = columns[r]
        a = arrays[name][sl] * scale  # type: ignore[index]
        good = ok[r][sl]
        for s, e in _runs(~good):
            if e - s > max_gap:
                problems.append(
                    f"landmark {name!r} (role {r!r}) is undigitised for {e - s} "
                    f"consecutive frames, frames {fr[s]}-{fr[e - 1]} "
                    f"(more than max_gap={max_gap})"
                )
        if not good.all():
            idx = np.flatnonzero(good)
            a = np.stack(
                [np.interp(np.arange(a.shape[0]), idx, a[idx, k]) for k in range(3)], axis=1
            )
        positions[r] = a
        digitised[r] = good
    if problems:
        raise InputError(
            f"{source}: "
            + "; ".join(problems[:6])
            + (f"; and {len(problems) - 6} more" if len(problems) > 6 else "")
        )
    names = {r: str(columns[r]) for r in roles}
    return LandmarkTracks(
        source=source,
        fps=fps,
        frames=fr,
        positions=positions,
        digitised=digitised,
        gravity=g,
        wind=wind_v,
        names=names,
        plumb=plumb_pts,
        unit=unit,
    )


__all__ = ["ROLES", "REQUIRED_ROLES", "LandmarkTracks", "tracks_from_arrays"]
