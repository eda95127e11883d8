"""Moth description files (TOML): masses, body, hinge, provenance; the wing as outlines or strips.

Format (``version = 1``), every length in ``[units] length``, every mass in ``[units] mass``::

    format = "mothbem-moth"        # optional on reading
    version = 1                    # optional on reading; must be 1
    name = "Manduca sexta, illustrative"

    [units]
    length = "mm"                  # m, cm, mm, um        (required)
    mass = "g"                     # kg, g, mg            (required)
    angle = "deg"                  # rad, deg             (required only with wing.hind_angle)

    [body]
    mass = 1.6                     # total mass m_t
    wing_mass = 0.045              # one combined (fore + hind) wing m_w
    length = 45.5                  # body length l_b, head to abdomen tip
    hinge = [3.0, -1.0]            # hinge from the COM, body-long frame (x to the head, z ventral)
    inertia = [1.0, 5.0, 5.0]      # optional: (I_xx, I_yy, I_zz) about the COM, body-long frame,
                                   # in [units] mass x length^2 (e.g. g mm^2)

    [wing]                         # either outlines ...
    family = "hawkmoth"            # or "silkmoth"
    n_strips = 200                 # optional, default 200
    body_axis = [0.0, 1.0]         # optional: tail -> head in the outlines' coordinates
    hind_angle = 40.0              # optional override, [units] angle
    flip = false                   # optional
    hinges = "coincide"            # optional: or "anatomical"

    [wing.fore]
    xy = [[0.0, 0.0], [1.5, 0.2], ...]   # or csv = "fore.csv" (relative to this file)
    hinge = [0.0, 0.0]
    tip = [0.5, 48.0]

    [wing.hind]
    ...

    # ... or strips (the wing frame of docs/model.md section 3):
    # [wing.strips]
    # r = [...]; c = [...]; e = [...]; dr = [...] (dr optional)

    [meta]                         # free-form provenance: sources, citations, notes
    citation = "..."

A CSV outline's coordinates are in the unit it declares (``# unit: mm`` or a unit column), else
in ``[units] length``; its landmarks may come from the TOML (``[units] length``) or the CSV.

:func:`write_moth` writes SI units (m, kg, rad) and exact float representations, so a file
written and read back gives the same strips, bit for bit; it writes the strips, or the outlines
and placement settings when given the :class:`~mothbem.geometry.outline.WingGeometry` the
wing came from. It writes atomically (a temporary file renamed over the target), so a failure
never leaves a half-written file.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from mothbem._util.files import atomic_write_text, read_text
from mothbem._util.validate import finite_array, finite_scalar, path_arg
from mothbem.conventions.units import length_factor
from mothbem.exceptions import FileFormatError, InputError
from mothbem.geometry.morphology import Body, Moth, Wing
from mothbem.geometry.outline import (
    FAMILIES,
    Outline,
    WingGeometry,
    geometry_from_outlines,
)
from mothbem.geometry.outline_csv import declared_point, parse_outline_csv

FORMAT = "mothbem-moth"


VERSION = 1


MASS_UNITS: dict[str, float] = {"kg": 1.0, "g": 1e-3, "mg": 1e-6}


ANGLE_UNITS: dict[str, float] = {"rad": 1.0, "deg": math.pi / 180.0}


_TOP = {"format", "version", "name", "units", "body", "wing", "meta"}


_UNITS = {"length", "mass", "angle"}


_BODY = {"mass", "wing_mass", "length", "hinge", "inertia"}


_WING_OUTLINES = {
    "name",
    "fore",
    "hind",
    "family",
    "n_strips",
    "hind_angle",
    "body_axis",
    "flip",
    "hinges",
}


_WING_STRIPS = {"name", "strips"}


_OUTLINE = {"xy", "csv", "hinge", "tip", "name", "repair", "implicit_close"}


_STRIPS = {"r", "c", "e", "dr"}


class _Reader:
    """Typed access to a parsed TOML document; every error names the file and the key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, key: str, problem: str) -> FileFormatError:
        return FileFormatError(
            f"{self.path}: {key}: {problem}" if key else f"{self.path}: {problem}"
        )

    def table(
        self, doc: dict[str, Any], key: str, dotted: str, allowed: set[str], required: bool = True
    ) -> dict[str, Any] | None:
        value = doc.get(key)
        if value is None:
            if required:
                raise self.fail(dotted, "missing table")
            return None
        if not isinstance(value, dict):
            raise self.fail(dotted, f"must be a table, got {type(value).__name__}")
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise self.fail(
                f"{dotted}.{unknown[0]}", f"unknown key (known: {', '.join(sorted(allowed))})"
            )
        return value

    def number(self, doc: dict[str, Any], key: str, dotted: str, **checks: bool) -> float:
        if key not in doc:
            raise self.fail(dotted, "missing key")
        value = doc[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(dotted, f"must be a number, got {value!r}")
        try:
            return finite_scalar("value", value, **checks)
        except ValueError as exc:
            raise self.fail(dotted, _bare(exc)) from None

    def array(self, doc: dict[str, Any], key: str, dotted: str, **kw: Any) -> np.ndarray:
        if key not in doc:
            raise self.fail(dotted, "missing key")
        value = doc[key]
        if not isinstance(value, list) or _not_numeric(value):
            raise self.fail(dotted, f"must be an array of numbers, got {_short(value)}")
        try:
            return finite_array("value", value, **kw)
        except ValueError as exc:
            raise self.fail(dotted, _bare(exc)) from None

    def string(
        self,
        doc: dict[str, Any],
        key: str,
        dotted: str,
        choices: Any = None,
        default: str | None = None,
    ) -> str | None:
        if key not in doc:
            return default
        value = doc[key]
        if not isinstance(value, str):
            raise self.fail(dotted, f"must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.fail(
                dotted,
                f"unknown value {value!r}: use one of "
                f"{', '.join(c for c in choices if c.isascii())}",
            )
        return value

    def boolean(self, doc: dict[str, Any], key: str, dotted: str) -> bool:
        value = doc.get(key, False)
        if not isinstance(value, bool):
            raise self.fail(dotted, f"must be true or false, got {value!r}")
        return value


def _not_numeric(value: Any) -> bool:
    """True if a (nested) list holds anything but numbers (bools count as not numbers)."""
    if isinstance(value, list):
        return any(_not_numeric(v) for v in value)
    return isinstance(value, bool) or not isinstance(value, (int, float, list))


def _bare(exc: ValueError) -> str:
    """A _validate message about "value" without the placeholder name."""
    text = str(exc)
    return text[len("value ") :] if text.startswith("value ") else text


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def read_moth(path: str | os.PathLike[str]) -> Moth:
    """Read a moth description file.

    Parameters
    ----------
    path : path-like
        A TOML file in the format of this module's notes.

    Returns
    -------
    Moth
        SI units; ``name`` from the file; ``meta`` the file's ``[meta]`` table.

    Raises
    ------
    ValueError
        Naming the file and the key: unreadable or invalid TOML, missing or unknown keys,
        missing or unknown units, bad values, outlines that fail their checks, both or neither of
        outlines and strips.
    """
    return read_moth_geometry(path)[0]


def read_moth_geometry(path: str | os.PathLike[str]) -> tuple[Moth, WingGeometry | None]:
    """Read a moth description file; also return the wing's geometry if it has outlines.

    Same as :func:`read_moth`, plus the :class:`~mothbem.geometry.outline.WingGeometry` (for
    plotting, and for :func:`write_moth`) when the wing is given as outlines, else None.

    Raises
    ------
    FileFormatError
        The file cannot be read, is not TOML, or a key is missing, unknown or of the wrong type
        (the message names the file and the key).
    """
    p = path_arg("path", path)
    rd = _Reader(p)
    text = read_text(p, "moth file")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise rd.fail("", f"not valid TOML: {exc}") from None
    if doc.get("format") == "mothbem-kinematics" or "coeffs" in doc:
        raise rd.fail(
            "", "this is a kinematics file (format 'mothbem-kinematics'), not a moth file"
        )
    unknown = sorted(set(doc) - _TOP)
    if unknown:
        raise rd.fail(unknown[0], f"unknown key (known: {', '.join(sorted(_TOP))})")
    fmt = rd.string(doc, "format", "format")
    if fmt is not None and fmt != FORMAT:
        raise rd.fail("format", f"expected {FORMAT!r}, got {fmt!r}")
    if "version" in doc and (isinstance(doc["version"], bool) or doc["version"] != VERSION):
        raise rd.fail("version", f"this mothbem reads version {VERSION}, got {doc['version']!r}")
    name = rd.string(doc, "name", "name")

    units = rd.table(doc, "units", "units", _UNITS)
    assert units is not None
    if "length" not in units:
        raise rd.fail("units.length", "missing: the length unit (m, cm, mm, um)")
    if "mass" not in units:
        raise rd.fail("units.mass", "missing: the mass unit (kg, g, mg)")
    k_len = length_factor(units["length"], where=f"{p}: units.length")
    k_mass = MASS_UNITS[rd.string(units, "mass", "units.mass", MASS_UNITS)]  # type: ignore[index]
    angle_unit = rd.string(units, "angle", "units.angle", ANGLE_UNITS)

    body_t = rd.table(doc, "body", "body", _BODY)
    assert body_t is not None
    hinge = rd.array(body_t, "hinge", "body.hinge", shape=(2,)) * k_len
    inertia = None
    if "inertia" in body_t:
        values = rd.array(body_t, "inertia", "body.inertia", shape=(3,), positive=True)
        inertia = tuple(float(v) * k_mass * k_len**2 for v in values)
    try:
        body = Body(
            mass=rd.number(body_t, "mass", "body.mass", positive=True) * k_mass,
            wing_mass=rd.number(body_t, "wing_mass", "body.wing_mass", nonnegative=True) * k_mass,
            length=rd.number(body_t, "length", "body.length", positive=True) * k_len,
            hinge=(float(hinge[0]), float(hinge[1])),
            inertia=inertia,  # type: ignore[arg-type]
        )
    except ValueError as exc:
        if str(exc).startswith(str(p)):
            raise
        raise rd.fail("body", str(exc)) from None

    wing_t = doc.get("wing")
    if not isinstance(wing_t, dict):
        raise rd.fail("wing", "missing table" if wing_t is None else "must be a table")
    has_strips, has_outlines = "strips" in wing_t, ("fore" in wing_t or "hind" in wing_t)
    if has_strips and has_outlines:
        raise rd.fail("wing", "give either wing.strips or wing.fore (+ wing.hind), not both")
    if not (has_strips or has_outlines):
        raise rd.fail("wing", "missing the wing: a wing.strips table or wing.fore (+ wing.hind)")
    geometry = None
    if has_strips:
        wing_t = rd.table(doc, "wing", "wing", _WING_STRIPS)
        assert wing_t is not None
        wing_name = rd.string(wing_t, "name", "wing.name")
        st = rd.table(wing_t, "strips", "wing.strips", _STRIPS)
        assert st is not None
        r, c, e = (rd.array(st, k, f"wing.strips.{k}", ndim=1) * k_len for k in ("r", "c", "e"))
        dr = rd.array(st, "dr", "wing.strips.dr") * k_len if "dr" in st else None
        try:
            wing = Wing(r, c, e, dr, name=wing_name)
        except ValueError as exc:
            raise rd.fail("wing.strips", str(exc)) from None
    else:
        wing_t = rd.table(doc, "wing", "wing", _WING_OUTLINES)
        assert wing_t is not None
        geometry = _read_geometry(rd, wing_t, k_len, angle_unit)
        wing = geometry.wing

    meta = doc.get("meta", {})
    if not isinstance(meta, dict):
        raise rd.fail("meta", "must be a table")
    return Moth(wing=wing, body=body, name=name, meta=meta), geometry


def _read_outline(rd: _Reader, t: dict[str, Any], key: str, k_len: float) -> Outline:
    dotted = f"wing.{key}"
    where = f"{rd.path}: {dotted}"
    has_xy, has_csv = "xy" in t, "csv" in t
    if has_xy == has_csv:
        raise rd.fail(dotted, 'give the outline as either xy = [[x, y], ...] or csv = "file"')
    marks: dict[str, Any] = {}
    declared: dict[str, str] = {}
    if has_csv:
        rel = rd.string(t, "csv", f"{dotted}.csv")
        assert rel is not None
        csv_path = rd.path.parent / rel  # an absolute rel stays absolute
        try:
            xy, declared = parse_outline_csv(csv_path)
            k_csv = (
                length_factor(declared["unit"], where=str(csv_path))
                if "unit" in declared
                else k_len
            )
        except ValueError as exc:
            raise rd.fail(f"{dotted}.csv", str(exc)) from None
        xy = xy * k_csv
    else:
        xy = rd.array(t, "xy", f"{dotted}.xy", ndim=2) * k_len
    for m in ("hinge", "tip"):
        if m in t:
            marks[m] = rd.array(t, m, f"{dotted}.{m}", shape=(2,)) * k_len
        elif has_csv:
            try:
                marks[m] = np.asarray(declared_point(declared, m, str(csv_path))) * k_csv
            except ValueError as exc:
                raise rd.fail(f"{dotted}.{m}", str(exc)) from None
        else:
            raise rd.fail(f"{dotted}.{m}", "missing key: the landmark [x, y]")
    name = rd.string(t, "name", f"{dotted}.name", default=declared.get("name", key))
    return Outline(
        xy,
        marks["hinge"],
        marks["tip"],
        unit="m",
        name=name,
        source=where,
        repair=rd.boolean(t, "repair", f"{dotted}.repair"),
        implicit_close=rd.boolean(t, "implicit_close", f"{dotted}.implicit_close"),
    )


def _read_geometry(
    rd: _Reader, w: dict[str, Any], k_len: float, angle_unit: str | None
) -> WingGeometry:
    fore_t = rd.table(w, "fore", "wing.fore", _OUTLINE)
    hind_t = rd.table(w, "hind", "wing.hind", _OUTLINE, required=False)
    assert fore_t is not None
    fore = _read_outline(rd, fore_t, "fore", k_len)
    hind = None if hind_t is None else _read_outline(rd, hind_t, "hind", k_len)
    family = rd.string(w, "family", "wing.family", FAMILIES, default="hawkmoth")
    n_strips = w.get("n_strips", 200)
    if isinstance(n_strips, bool) or not isinstance(n_strips, int) or n_strips < 1:
        raise rd.fail("wing.n_strips", f"must be an integer >= 1, got {n_strips!r}")
    hind_angle = None
    if "hind_angle" in w:
        if angle_unit is None:
            raise rd.fail("units.angle", "missing: wing.hind_angle needs the angle unit (rad, deg)")
        hind_angle = rd.number(w, "hind_angle", "wing.hind_angle") * ANGLE_UNITS[angle_unit]
    body_axis = rd.array(w, "body_axis", "wing.body_axis", shape=(2,)) if "body_axis" in w else None
    hinges = rd.string(w, "hinges", "wing.hinges", ("coincide", "anatomical"), default="coincide")
    try:
        return geometry_from_outlines(
            fore,
            hind,
            family=family or "hawkmoth",
            n_strips=n_strips,
            hind_angle=hind_angle,
            body_axis=body_axis,
            flip=rd.boolean(w, "flip", "wing.flip"),
            hinges=hinges,  # type: ignore[arg-type]
            name=rd.string(w, "name", "wing.name"),
            where=f"{rd.path}: wing",
        )
    except ValueError as exc:
        if str(exc).startswith(str(rd.path)):
            raise
        raise rd.fail("wing", str(exc)) from None


def _plain(value: Any, key: str) -> Any:
    """``value`` as TOML-serialisable Python data, or ValueError naming ``key``."""
    if isinstance(value, (bool, str, _dt.datetime, _dt.date, _dt.time)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), key)
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{key}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise InputError(f"{key}: TOML keys must be strings, got {k!r}")
            out[k] = _plain(v, f"{key}.{k}")
        return out
    raise InputError(f"{key}: cannot be written to TOML: {type(value).__name__} {_short(value)}")


def _floats(arr: np.ndarray) -> list[Any]:
    return np.asarray(arr, dtype=float).tolist()


def _outline_table(o: Outline) -> dict[str, Any]:
    ring = np.vstack([o.xy, o.xy[:1]])  # explicitly closed, so it reads back the same
    t: dict[str, Any] = {"hinge": _floats(o.hinge), "tip": _floats(o.tip), "xy": _floats(ring)}
    if o.name:
        t["name"] = o.name
    return t


def write_moth(
    moth: Moth, path: str | os.PathLike[str], *, geometry: WingGeometry | None = None
) -> None:
    """Write a moth description file (SI units), atomically.

    Parameters
    ----------
    moth : Moth
        The moth; its ``meta`` must hold only TOML-serialisable values (str, numbers, bools,
        dates, lists, tables).
    path : path-like
        Target file; replaced if it exists. Nothing is written if anything fails.
    geometry : WingGeometry, optional
        The outlines the wing was built from (from
        :func:`~mothbem.geometry.outline.geometry_from_outlines` or :func:`read_moth_geometry`):
        writes the outlines and the placement settings instead of the strips; reading the file back
        rebuilds the same strips exactly. Its wing must equal ``moth.wing``.

    Raises
    ------
    ValueError
        If ``moth`` is not a Moth, ``geometry`` doesn't match its wing or has no outlines,
        or ``meta`` holds a value TOML can't represent (the key is named).
    """
    import tomli_w

    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    b, w = moth.body, moth.wing
    doc: dict[str, Any] = {"format": FORMAT, "version": VERSION}
    if moth.name is not None:
        doc["name"] = moth.name
    doc["units"] = {"length": "m", "mass": "kg", "angle": "rad"}
    doc["body"] = {
        "mass": b.mass,
        "wing_mass": b.wing_mass,
        "length": b.length,
        "hinge": [float(b.hinge[0]), float(b.hinge[1])],
    }
    if b.inertia is not None:
        doc["body"]["inertia"] = [float(i) for i in b.inertia]
    wing: dict[str, Any] = {}
    if w.name is not None:
        wing["name"] = w.name
    if geometry is None:
        wing["strips"] = {
            "r": _floats(w.r),
            "c": _floats(w.c),
            "e": _floats(w.e),
            "dr": _floats(w.dr),
        }
    else:
        if not isinstance(geometry, WingGeometry):
            raise InputError(f"geometry must be a WingGeometry, got {type(geometry).__name__}")
        if not geometry.outlines:
            raise InputError(
                "geometry has no source outlines (it was built from one wing-frame "
                "polygon); write the strips instead (geometry=None)"
            )
        if geometry.wing != w:
            raise InputError(
                "geometry's wing is not moth.wing: pass the geometry the wing was built from"
            )
        st = geometry.settings
        wing["family"] = st.get("family") or "hawkmoth"
        wing["n_strips"] = int(st.get("n_strips", w.n_strips))
        if st.get("hind_angle") is not None:
            wing["hind_angle"] = float(st["hind_angle"])
        if st.get("body_axis") is not None:
            wing["body_axis"] = _floats(np.asarray(st["body_axis"]))
        wing["flip"] = bool(st.get("flip", False))
        wing["hinges"] = st.get("hinges", "coincide")
        wing["fore"] = _outline_table(geometry.outlines[0])
        if len(geometry.outlines) > 1:
            wing["hind"] = _outline_table(geometry.outlines[1])
    doc["wing"] = wing
    if moth.meta:
        doc["meta"] = _plain(dict(moth.meta), "meta")
    text = "# mothbem moth description (SI units: m, kg, rad)\n" + tomli_w.dumps(doc)
    atomic_write_text(path_arg("path", path), text)


__all__ = ["FORMAT", "VERSION", "read_moth", "read_moth_geometry", "write_moth"]
