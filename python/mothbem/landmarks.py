"""3-D landmark tracks from XMALab / DLTdv exports (SI section D).

:func:`read_landmarks` reads one CSV of digitised 3-D points (one row a frame) and maps the file's
landmark names to the roles the kinematics extraction needs. Undigitised frames are linearly
interpolated (up to a run of ``max_gap`` frames); smoothing is left to the extraction, which must
know the window (see :func:`moving_average` and :func:`mothbem.extract.extract_kinematics`).

File layouts read
-----------------
* **XMALab**, "Export 3D points" (one file): header ``<name>_X , <name>_Y , <name>_Z , ...``
  (separators ``" , "``), an optional first column ``Frame`` (1-based frame numbers), ``NaN``
  where a marker was not tracked. Unnamed markers are ``marker001``, ``marker002``, ...; a filtered
  export appends ``_<f>Hz`` to the name (``head_20Hz_X``), which is then part of the name.
* **DLTdv** (5-8), ``*xyzpts.csv``: header ``pt1_X,pt1_Y,pt1_Z,pt2_X,...``, ``NaN`` for
  undigitised, no frame column.
* In general: a header cell ``<name><sep><axis>`` with ``<sep>`` one of ``_``, ``.``, ``-``, a
  space, and ``<axis>`` one of ``X, Y, Z`` (any case), optionally followed by a unit in brackets
  (``head_X (mm)``, ``head_X [mm]``); a column named ``frame`` (any case) gives frame numbers
  (missing numbers become undigitised rows); other columns (``time``, residuals ...) are ignored.
  Separators ``,``, ``;`` or tab; ``#`` lines are comments. Empty cells and ``NaN``, ``nan``,
  ``NA``, ``N/A``, ``null`` are "not digitised". A file without a header row is read as DLTdv's
  ``pt1, pt2, ...`` in column triplets.
* DLTdv's and XMALab's 2-D files (``pt1_cam1_X, pt1_cam1_Y``) hold camera coordinates, not 3-D
  points; they are recognised and refused with a message saying so.

Roles (``columns`` maps role -> landmark name)
----------------------------------------------
``head`` (rostral tip of the head), ``thorax`` (thorax-abdomen junction, taken as the COM),
``abdomen`` (caudal tip), ``hinge_left``, ``hinge_right`` (forewing hinges), ``wingtip`` (right
wing tip), ``trailing_edge`` (a point on the right wing's trailing edge), and ``plumb``: a list of
two or more names along a plumb line, top first. ``gravity=(gx, gy, gz)`` may replace ``plumb``.
Required: ``head``, ``thorax``, ``hinge_right``, ``wingtip``, ``trailing_edge`` and one of
``plumb`` / ``gravity``; ``abdomen`` and ``hinge_left`` are optional (the abdomen is read and
carried along; the left hinge checks the file's handedness).

Wind
----
``wind`` is the velocity of the **air** in the file's frame, m/s. The extraction's body velocity
relative to the air is ``v_body - wind``. In a tunnel whose air flows toward the file's ``-X`` at
0.7 m/s, ``wind=(-0.7, 0, 0)``; a moth holding station then flies at ``u = +0.7`` m/s.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import finite_array, finite_scalar, positive_int

Array = NDArray[np.float64]

#: All roles, in the order used for reports.
ROLES: tuple[str, ...] = ("head", "thorax", "abdomen", "hinge_left", "hinge_right", "wingtip",
                          "trailing_edge")
#: Roles that must be mapped.
REQUIRED_ROLES: tuple[str, ...] = ("head", "thorax", "hinge_right", "wingtip", "trailing_edge")
#: Length units understood, with their size in metres.
UNITS: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
#: Smallest span of the plumb points, m: closer points count as coincident.
MIN_PLUMB_SPAN = 5e-3

_MISSING = {"", "nan", "na", "n/a", "null", "none", "-"}
_HEADER_RE = re.compile(r"^(?P<name>.+?)[ _.\-](?P<axis>[xyzXYZ])"
                        r"(?:\s*[\(\[][^\)\]]*[\)\]])?$")
_CAM_RE = re.compile(r"[ _.\-]cam\d+$", re.IGNORECASE)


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

    def smoothed(self, window: int = 10) -> "LandmarkTracks":
        """The tracks smoothed by :func:`moving_average` of ``window`` frames, without the first
        and last ``window // 2`` frames (where the window does not fit)."""
        h = (moving_average_weights(window).size - 1) // 2
        if self.n_frames <= 2 * h:
            raise ValueError(f"{self.source}: {self.n_frames} frames are too few for a "
                             f"{window}-frame moving average")
        sl = slice(h, self.n_frames - h)
        return LandmarkTracks(
            source=self.source, fps=self.fps, frames=self.frames[sl],
            positions={r: moving_average(p, window)[sl] for r, p in self.positions.items()},
            digitised={r: d[sl] for r, d in self.digitised.items()}, gravity=self.gravity,
            wind=self.wind, names=self.names, plumb=self.plumb, unit=self.unit)

    def interpolated_fraction(self, role: str) -> float:
        """Fraction of frames of ``role`` that were interpolated."""
        return float(1.0 - np.mean(self.digitised[role]))

    def __repr__(self) -> str:
        interp = max((self.interpolated_fraction(r) for r in self.roles), default=0.0)
        grav = "plumb line" if self.plumb is not None else "given"
        return (f"LandmarkTracks({self.source!r}, {self.n_frames} frames "
                f"{int(self.frames[0])}-{int(self.frames[-1])} at {self.fps:g} fps, "
                f"roles={list(self.roles)}, gravity {grav}, wind={np.round(self.wind, 3).tolist()}"
                f" m/s, max interpolated {100 * interp:.1f} %)")


# -- reading --------------------------------------------------------------------------------------
def _split(line: str, delim: str) -> list[str]:
    return [c.strip().strip('"').strip("'").strip() for c in line.split(delim)]


def _is_number(cell: str) -> bool:
    if cell.lower() in _MISSING:
        return True
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _parse_header(cells: Sequence[str], source: str) -> tuple[dict[str, dict[str, int]], int | None,
                                                              list[str]]:
    """Landmark name -> {axis: column}; the frame column; 2-D camera names found."""
    groups: dict[str, dict[str, int]] = {}
    frame_col: int | None = None
    cams: list[str] = []
    for j, cell in enumerate(cells):
        if cell.lower() in ("frame", "frames", "frame number", "frame_number"):
            frame_col = j
            continue
        m = _HEADER_RE.match(cell)
        if not m:
            continue
        name, axis = m.group("name").strip(), m.group("axis").upper()
        if _CAM_RE.search(name):
            cams.append(name)
        axes = groups.setdefault(name, {})
        if axis in axes:
            raise ValueError(f"{source}: column {cell!r} (column {j + 1}) repeats axis {axis} "
                             f"of landmark {name!r}")
        axes[axis] = j
    return groups, frame_col, cams


def _read_table(path: Path) -> tuple[dict[str, Array], NDArray[np.int64] | None, list[str]]:
    """Parse a CSV into landmark name -> (N, 3) raw values (file units, NaN where missing)."""
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ValueError(f"{source}: cannot read the file ({exc.strerror or exc})") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{source}: the file is empty")
    first = lines[0][1]
    delim = max((",", ";", "\t"), key=first.count)
    if first.count(delim) == 0:
        raise ValueError(f"{source}: line {lines[0][0]} has no ',', ';' or tab separators")
    cells = _split(first, delim)
    has_header = not all(_is_number(c) for c in cells)
    if has_header:
        groups, frame_col, cams = _parse_header(cells, source)
        body = lines[1:]
    else:
        if len(cells) % 3:
            raise ValueError(f"{source}: no header row and {len(cells)} columns, not a multiple "
                             "of 3, so the columns cannot be read as pt1_X, pt1_Y, pt1_Z, ...")
        groups = {f"pt{k + 1}": {"X": 3 * k, "Y": 3 * k + 1, "Z": 3 * k + 2}
                  for k in range(len(cells) // 3)}
        frame_col, cams = None, []
        body = lines
    ncol = len(cells)
    rows: list[list[float]] = []
    for lineno, ln in body:
        parts = _split(ln, delim)
        if len(parts) != ncol:
            raise ValueError(f"{source}: line {lineno} has {len(parts)} fields, expected {ncol}")
        try:
            rows.append([np.nan if c.lower() in _MISSING else float(c) for c in parts])
        except ValueError:
            bad = next(c for c in parts if c.lower() not in _MISSING and not _is_number(c))
            raise ValueError(f"{source}: line {lineno}: {bad!r} is not a number") from None
    data = np.array(rows, dtype=float).reshape(len(rows), ncol)
    frames: NDArray[np.int64] | None = None
    if frame_col is not None:
        fr = data[:, frame_col]
        if not np.isfinite(fr).all() or (fr != np.round(fr)).any():
            raise ValueError(f"{source}: the frame column holds non-integer or missing values")
        frames = fr.astype(np.int64)
    out: dict[str, Array] = {}
    for name, axes in groups.items():
        if set(axes) == {"X", "Y", "Z"}:
            out[name] = data[:, [axes["X"], axes["Y"], axes["Z"]]]
    return out, frames, sorted(set(cams))


def list_landmarks(path: str | os.PathLike[str]) -> list[str]:
    """The 3-D landmark names found in a CSV's header (in file order)."""
    table, _, _ = _read_table(Path(path))
    return list(table)


def read_landmarks(path: str | os.PathLike[str], columns: Mapping[str, str | Sequence[str]], *,
                   fps: float, unit: str = "mm", wind: ArrayLike,
                   gravity: ArrayLike | None = None, max_gap: int = 3,
                   min_plumb_span: float = MIN_PLUMB_SPAN) -> LandmarkTracks:
    """Read an XMALab / DLTdv 3-D points CSV into :class:`LandmarkTracks`.

    Parameters
    ----------
    path : path-like
        The CSV (layouts: see the module docstring).
    columns : mapping
        Role -> the file's landmark name (the part before ``_X``); ``plumb`` -> a list of two or
        more names along the plumb line, top first. Roles: ``head``, ``thorax``, ``abdomen``,
        ``hinge_left``, ``hinge_right``, ``wingtip``, ``trailing_edge``, ``plumb``.
    fps : float
        Frame rate, Hz.
    unit : {"mm", "cm", "m"}
        Length unit of the file.
    wind : (3,) array_like
        Velocity of the air in the file's frame, m/s (e.g. ``(-0.7, 0, 0)`` for a tunnel
        blowing toward ``-X``). Body velocity relative to the air is ``v_body - wind``.
    gravity : (3,) array_like, optional
        Direction of gravity (down) in the file's frame, any length; replaces ``plumb``.
    max_gap : int
        Longest run of undigitised frames (per landmark) that is interpolated; a longer run
        inside the digitised span is an error. Leading and trailing undigitised frames are
        trimmed instead (to the span where every landmark has been digitised). The plumb
        points are static: they are averaged over the frames where they were digitised.
    min_plumb_span : float
        Plumb points closer together than this (m) count as coincident.

    Returns
    -------
    LandmarkTracks

    Raises
    ------
    ValueError
        Naming the file, the landmark and the frames: a role not mapped or mapped to a name
        without ``_X, _Y, _Z`` columns, coincident plumb points, a gap longer than
        ``max_gap``, too few frames.
    """
    p = Path(path)
    table, frames, cams = _read_table(p)
    source = str(p)
    missing = sorted({nm for nm in _names_of(columns) if nm not in table})
    if missing:
        found = ", ".join(list(table)[:20]) or "none"
        hint = (f"; the file holds 2-D camera columns ({', '.join(cams[:4])}...), which are image "
                "coordinates, not 3-D points: export the 3-D (xyz) points instead") if cams else ""
        roles = [r for r, v in columns.items()
                 if (v in missing if isinstance(v, str) else any(x in missing for x in v))]
        raise ValueError(f"{source}: no columns {', '.join(f'{m}_X/_Y/_Z' for m in missing)} for "
                         f"landmark(s) {missing} (role(s) {roles}); landmarks in the file: "
                         f"{found}{hint}")
    if frames is not None:
        order = np.argsort(frames, kind="stable")
        frames = frames[order]
        dup = frames[1:][np.diff(frames) == 0]
        if dup.size:
            raise ValueError(f"{source}: frame number(s) {dup[:5].tolist()} appear twice")
        full = np.arange(frames[0], frames[-1] + 1)
        idx = frames - frames[0]
        filled = {}
        for nm, arr in table.items():
            a = np.full((full.size, 3), np.nan)
            a[idx] = arr[order]
            filled[nm] = a
        table, frames = filled, full
    return tracks_from_arrays(table, columns, fps=fps, unit=unit, wind=wind, gravity=gravity,
                              source=source, max_gap=max_gap, frames=frames,
                              min_plumb_span=min_plumb_span)


def _names_of(columns: Mapping[str, str | Sequence[str]]) -> list[str]:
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


def _frames_text(frames: Sequence[int], limit: int = 8) -> str:
    fr = list(frames)
    text = ", ".join(str(f) for f in fr[:limit])
    return text + (f", ... ({len(fr)} in all)" if len(fr) > limit else "")


def tracks_from_arrays(landmarks: Mapping[str, ArrayLike],
                       columns: Mapping[str, str | Sequence[str]], *, fps: float,
                       unit: str = "mm", wind: ArrayLike, gravity: ArrayLike | None = None,
                       source: str = "<arrays>", max_gap: int = 3,
                       frames: ArrayLike | None = None,
                       min_plumb_span: float = MIN_PLUMB_SPAN) -> LandmarkTracks:
    """Build :class:`LandmarkTracks` from arrays (name -> (N, 3) in ``unit``, NaN = missing).

    The checks, trimming and interpolation of :func:`read_landmarks`; ``source`` labels errors.
    ``frames`` are the frame numbers of the rows (default 0, 1, ...).
    """
    fps = finite_scalar("fps", fps, positive=True)
    max_gap = positive_int("max_gap", max_gap, minimum=0)
    if unit not in UNITS:
        raise ValueError(f"{source}: unit must be one of {sorted(UNITS)}, got {unit!r}")
    scale = UNITS[unit]
    wind_v = finite_array("wind", wind, shape=(3,))
    if not isinstance(columns, Mapping):
        raise ValueError(f"{source}: columns must be a mapping of role -> landmark name")
    unknown = sorted(set(columns) - set(ROLES) - {"plumb"})
    if unknown:
        raise ValueError(f"{source}: unknown role(s) {unknown} in columns; roles are "
                         f"{list(ROLES) + ['plumb']}")
    missing_roles = [r for r in REQUIRED_ROLES if r not in columns]
    if missing_roles:
        raise ValueError(f"{source}: columns has no landmark for role(s) {missing_roles} "
                         f"(required: {list(REQUIRED_ROLES)})")
    has_plumb = "plumb" in columns and columns["plumb"] is not None
    if has_plumb == (gravity is not None):
        raise ValueError(f"{source}: give exactly one of columns['plumb'] (a plumb line) and "
                         "gravity=(gx, gy, gz)")
    for r in ROLES:
        if r in columns and not isinstance(columns[r], str):
            raise ValueError(f"{source}: columns[{r!r}] must be a landmark name (str), "
                             f"got {columns[r]!r}")
    if columns["wingtip"] == columns["hinge_right"]:
        raise ValueError(f"{source}: roles 'wingtip' and 'hinge_right' are both mapped to "
                         f"landmark {columns['wingtip']!r}; the hinge coincides with the tip in "
                         "every frame")
    arrays: dict[str, Array] = {}
    for nm, arr in landmarks.items():
        a = np.asarray(arr, dtype=float)
        if a.ndim != 2 or a.shape[1] != 3:
            raise ValueError(f"{source}: landmark {nm!r} must be (N, 3), got {a.shape}")
        arrays[str(nm)] = a
    needed = _names_of({k: v for k, v in columns.items() if v is not None})
    absent = [nm for nm in needed if nm not in arrays]
    if absent:
        raise ValueError(f"{source}: no data for landmark(s) {absent}; have {list(arrays)}")
    n_rows = {arrays[nm].shape[0] for nm in needed}
    if len(n_rows) != 1:
        raise ValueError(f"{source}: landmarks have different numbers of frames {sorted(n_rows)}")
    n_all = n_rows.pop()
    fr_all = np.arange(n_all, dtype=np.int64) if frames is None else \
        np.asarray(frames, dtype=np.int64)
    if fr_all.shape != (n_all,):
        raise ValueError(f"{source}: frames has shape {fr_all.shape}, expected ({n_all},)")

    # gravity
    plumb_pts: Array | None = None
    if has_plumb:
        pl = columns["plumb"]
        if isinstance(pl, str) or len(pl) < 2:
            raise ValueError(f"{source}: columns['plumb'] must list two or more landmark names "
                             f"along the plumb line, top first; got {pl!r}")
        means = []
        for nm in pl:
            a = arrays[nm]
            ok = np.isfinite(a).all(axis=1)
            if not ok.any():
                raise ValueError(f"{source}: plumb landmark {nm!r} is not digitised in any frame")
            means.append(a[ok].mean(axis=0) * scale)
        plumb_pts = np.array(means)
        span = max(float(np.linalg.norm(a - b)) for a in plumb_pts for b in plumb_pts)
        if span < min_plumb_span:
            used = np.flatnonzero(np.isfinite(arrays[pl[0]]).all(axis=1))
            raise ValueError(f"{source}: plumb points {list(pl)} coincide: they span "
                             f"{1e3 * span:.3f} mm (< {1e3 * min_plumb_span:g} mm), so they give "
                             f"no direction of gravity (digitised in frames "
                             f"{_frames_text(fr_all[used].tolist(), 4)})")
        c = plumb_pts - plumb_pts.mean(axis=0)
        g = np.linalg.svd(c)[2][0]
        if g @ (plumb_pts[-1] - plumb_pts[0]) < 0:
            g = -g
    else:
        gv = finite_array("gravity", gravity, shape=(3,))
        ng = float(np.linalg.norm(gv))
        if ng == 0.0:
            raise ValueError(f"{source}: gravity must be a non-zero vector, got {gv.tolist()}")
        g = gv / ng

    # trim to the span where every moving landmark has been digitised, check gaps, interpolate
    roles = [r for r in ROLES if r in columns]
    ok = {r: np.isfinite(arrays[columns[r]]).all(axis=1) for r in roles}  # type: ignore[index]
    for r in roles:
        if ok[r].sum() < 2:
            raise ValueError(f"{source}: landmark {columns[r]!r} (role {r!r}) is digitised in "
                             f"{int(ok[r].sum())} frame(s); need at least 2")
    first = max(int(np.argmax(ok[r])) for r in roles)
    last = min(n_all - 1 - int(np.argmax(ok[r][::-1])) for r in roles)
    if last - first + 1 < 3:
        raise ValueError(f"{source}: the landmarks are digitised together in fewer than 3 frames "
                         f"(common span frames {fr_all[min(first, n_all - 1)]}-"
                         f"{fr_all[max(last, 0)]})")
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
                problems.append(f"landmark {name!r} (role {r!r}) is undigitised for {e - s} "
                                f"consecutive frames, frames {fr[s]}-{fr[e - 1]} "
                                f"(more than max_gap={max_gap})")
        if not good.all():
            idx = np.flatnonzero(good)
            a = np.stack([np.interp(np.arange(a.shape[0]), idx, a[idx, k]) for k in range(3)],
                         axis=1)
        positions[r] = a
        digitised[r] = good
    if problems:
        raise ValueError(f"{source}: " + "; ".join(problems[:6])
                         + (f"; and {len(problems) - 6} more" if len(problems) > 6 else ""))
    names = {r: str(columns[r]) for r in roles}
    return LandmarkTracks(source=source, fps=fps, frames=fr, positions=positions,
                          digitised=digitised, gravity=g, wind=wind_v, names=names,
                          plumb=plumb_pts, unit=unit)


# -- smoothing ------------------------------------------------------------------------------------
def moving_average_weights(window: int) -> Array:
    """Weights of the centred moving average of ``window`` frames.

    Odd ``window``: ``window`` equal weights. Even ``window``: ``window + 1`` taps, the two end
    taps at half weight (the centred "2 x W" moving average), so that the filter has no delay.
    ``window = 1`` is no smoothing.
    """
    window = positive_int("smoothing window", window)
    if window % 2:
        return np.full(window, 1.0 / window)
    w = np.full(window + 1, 1.0 / window)
    w[0] = w[-1] = 0.5 / window
    return w


def moving_average(x: ArrayLike, window: int, axis: int = 0) -> Array:
    """Centred moving average of ``window`` frames along ``axis``.

    The first and last ``window // 2`` entries, where the window does not fit, are NaN.
    """
    a = np.asarray(x, dtype=float)
    w = moving_average_weights(window)
    h = (w.size - 1) // 2
    if h == 0:
        return a.copy()
    a = np.moveaxis(a, axis, 0)
    n = a.shape[0]
    out = np.full_like(a, np.nan)
    if n > 2 * h:
        cs = np.cumsum(np.concatenate([np.zeros((1,) + a.shape[1:]), a]), axis=0)
        if window % 2:
            out[h:n - h] = (cs[2 * h + 1:] - cs[:n - 2 * h]) / window
        else:
            inner = (cs[2 * h:n] - cs[1:n - 2 * h + 1])          # taps -h+1 .. h-1
            out[h:n - h] = (inner + 0.5 * (a[:n - 2 * h] + a[2 * h:])) / window
    return np.moveaxis(out, 0, axis)


def moving_average_gain(frequency: ArrayLike, window: int, fps: float) -> Array:
    """Gain of :func:`moving_average` at ``frequency`` (Hz) for frames at ``fps`` (Hz).

    For example, ``window=10`` at 2000 fps: 0.975, 0.90, 0.79 at 25, 50, 75 Hz; at 67 Hz
    (a 30-frame wingstroke) the third harmonic (201 Hz) is all but removed (gain ~ 0).
    """
    w = moving_average_weights(window)
    h = (w.size - 1) // 2
    k = np.arange(-h, h + 1)
    om = 2.0 * np.pi * np.asarray(frequency, dtype=float) / fps
    return np.tensordot(np.cos(np.multiply.outer(om, k)), w, axes=([-1], [0]))


__all__: Sequence[Any] = ("LandmarkTracks", "read_landmarks", "tracks_from_arrays",
                          "list_landmarks", "moving_average", "moving_average_gain",
                          "moving_average_weights", "ROLES", "REQUIRED_ROLES", "UNITS")
