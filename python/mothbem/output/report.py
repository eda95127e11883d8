"""A self-contained HTML report: morphometrics, kinematics, trim results, powers and figures.

The page embeds its figures (PNG as base64 data, SVG inline-free as data URIs too), so one file
reads offline; it is written atomically.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mothbem._util.files import atomic_write_text
from mothbem.exceptions import InputError
from mothbem.kinematics.series import ANGLES, VARIABLES, Kinematics

_MIME = {".png": "image/png", ".svg": "image/svg+xml"}


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
th { background: #f4f4f4; } td:first-child, th:first-child { text-align: left; }
figure { margin: 1em 0; } figcaption { font-size: 0.85em; color: #555; }
img { max-width: 100%; } .note { font-size: 0.85em; color: #555; }
.bad { color: #b00; font-weight: bold; }
"""


def _fmt(x: Any) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        if not math.isfinite(x):
            return "undefined"
        return f"{x:.4g}"
    return html.escape(str(x))


def table(
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str] | None = None,
    caption: str | None = None,
) -> str:
    """An HTML table of ``rows`` (dicts), columns in ``columns`` order (default: first row's)."""
    if not rows:
        return "<p class='note'>(none)</p>"
    cols = list(columns or rows[0].keys())
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join(
        "<tr>" + "".join(f"<td>{_fmt(r.get(c, ''))}</td>" for c in cols) + "</tr>" for r in rows
    )
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<tr>{head}</tr>{body}</table>"


def kinematics_rows(kin: Kinematics) -> list[dict[str, Any]]:
    """One row per parameter: mean, p-p (deg or m/s) and the seven coefficients (rad, m/s)."""
    rows = []
    for v in VARIABLES:
        k = math.degrees(1.0) if v in ANGLES else 1.0
        unit = "deg" if v in ANGLES else "m/s"
        row: dict[str, Any] = {
            "parameter": v,
            "unit": unit,
            "mean": kin.mean(v) * k,
            "p-p": kin.pp(v) * k,
        }
        row.update(dict(zip(("a0", "a1", "a2", "a3", "b1", "b2", "b3"), kin.coeffs[v])))
        rows.append(row)
    return rows


def figure_html(path: str | os.PathLike[str], caption: str = "") -> str:
    """An embedded figure (data URI) with the file's name as its ``alt`` and ``data-file``."""
    p = Path(path)
    mime = _MIME.get(p.suffix.lower())
    if mime is None:
        raise InputError(f"{p}: the report embeds PNG or SVG figures only")
    data = base64.b64encode(p.read_bytes()).decode("ascii")
    name = html.escape(p.name)
    return (
        f"<figure><img src='data:{mime};base64,{data}' alt='{name}' data-file='{name}'>"
        f"<figcaption>{html.escape(caption or p.name)}</figcaption></figure>"
    )


def write_report(
    path: str | os.PathLike[str],
    *,
    title: str,
    sections: Iterable[tuple[str, str]],
    notes: Sequence[str] = (),
) -> Path:
    """Write the page: ``sections`` are (heading, HTML body) pairs, in order.

    Build the bodies with :func:`table`, :func:`kinematics_rows` and :func:`figure_html`.
    """
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f"<p class='note'>Written by mothbem on {stamp}. Model: the quasi-steady "
        "blade-element model of Aiello, Sikandar et al. (2021), J. R. Soc. Interface 18: "
        "20210632 (supplementary text), as fixed by mothbem's model contract.</p>",
    ]
    parts += [f"<p class='note'>{html.escape(n)}</p>" for n in notes]
    for heading, body in sections:
        parts.append(f"<h2>{html.escape(heading)}</h2>{body}")
    parts.append("</body></html>")
    p = Path(path)
    atomic_write_text(p, "\n".join(parts))
    return p


#: Captions of the report's standard figures.
CAPTIONS = {
    "wing.png": "The combined wing, its strips, pitching axis and quarter chord",
    "kinematics.png": "Kinematics over one wingstroke (bold: mean)",
    "forces.png": "Aerodynamic force components, normalised by weight",
    "aero_inertial.png": "Aerodynamic (solid) and inertial (dashed) force",
}


def _draw_figures(
    moth: Any, kin: Kinematics, res: Any, figure_dir: Path, wingstrokes: Sequence[Any]
) -> dict[str, Path]:
    from mothbem.output import figures

    figs = {
        "wing.png": lambda p: figures.plot_wing(moth.wing, path=p),
        "kinematics.png": lambda p: figures.plot_kinematics(kin, wingstrokes, path=p),
        "forces.png": lambda p: figures.plot_forces(res, path=p),
        "aero_inertial.png": lambda p: figures.plot_aero_inertial(res, path=p),
    }
    paths = {}
    for name, draw in figs.items():
        paths[name] = figure_dir / name
        draw(paths[name])
    return paths


def _model_sections(moth: Any, kin: Kinematics, res: Any) -> list[tuple[str, str]]:
    from mothbem.geometry.measures import MORPHOMETRIC_UNITS, morphometrics

    mrows = [
        {"quantity": k, "value": v, "unit": MORPHOMETRIC_UNITS.get(k, "")}
        for k, v in morphometrics(moth).items()
        if not isinstance(v, dict)
    ]
    caption = f"{kin.name or ''}: n = {kin.n:.3f} Hz, beta_r = {math.degrees(kin.beta_r):.3f} deg"
    eval_rows = [
        {"quantity": "Fx / mg", "value": res.residuals[0]},
        {"quantity": "Fz / mg", "value": res.residuals[1] - 1.0},
        {"quantity": "My / (mg r2)", "value": res.residuals[2]},
    ]
    eval_rows += [{"quantity": f"P {k} (W/kg)", "value": v} for k, v in res.power.per_kg.items()]
    return [
        ("Morphometrics", table(mrows)),
        ("Kinematics", table(kinematics_rows(kin), caption=caption)),
        (f"Evaluation (k_L = {res.k_L:.3f}, k_D = {res.k_D:.3f})", table(eval_rows)),
    ]


def _trim_sections(
    moth: Any, trims: Mapping[str, Any], figure_dir: Path, paths: dict[str, Path]
) -> tuple[list[tuple[str, str]], dict[str, str]]:
    """The trim table, and per condition the trimmed power and a force figure (added to
    ``paths``); returns the sections and the new figures' captions."""
    from mothbem.equilibrium import trim_table
    from mothbem.model.evaluation import evaluate
    from mothbem.output import figures

    rows = [dict(r) for r in trim_table(dict(trims)).rows()]
    sections = [("Trim search", table(rows))]
    captions = {}
    for label, t in trims.items():
        tres = evaluate(moth, t.best.kinematics, k_L=t.best.k_L, k_D=t.best.k_D)
        name = "trimmed_forces_" + "".join(ch if ch.isalnum() else "_" for ch in label) + ".png"
        paths[name] = figure_dir / name
        figures.plot_forces(
            tres,
            path=paths[name],
            title=f"trimmed at {label}" + ("" if t.trimmed else " (NOT trimmed)"),
        )
        captions[name] = f"Force components of the trimmed kinematics, {label}"
        pr = [{"quantity": f"P {k} (W/kg)", "value": v} for k, v in tres.power.per_kg.items()]
        sections.append((f"Power, trimmed at {label}", table(pr)))
    return sections, captions


def build_report(
    out: Path,
    moth: Any,
    kin: Kinematics,
    res: Any,
    *,
    trims: Mapping[str, Any] | None = None,
    figure_dir: Path,
    wingstrokes: Sequence[Any] = (),
    notes: Sequence[str] = (),
) -> dict[str, Path]:
    """The whole report of one moth: figures into ``figure_dir``, one HTML page at ``out``.

    Parameters
    ----------
    out : Path
        The HTML file (written atomically).
    moth, kin, res
        The moth, its kinematics and their :class:`~mothbem.model.results.EvaluationResult`.
    trims : mapping of str to TrimResult, optional
        Trim results by condition label ("recorded speed", "2 m/s").
    figure_dir : Path
        Where the figures are drawn (PNG) before they are embedded.
    wingstrokes : sequence of Kinematics
        Single wingstrokes drawn under the mean in the kinematics figure.
    notes : sequence of str
        Notes printed under the title.

    Returns
    -------
    dict of str to Path
        The figures, by file name.

    Raises
    ------
    InputError
        A figure cannot be embedded (not PNG or SVG).
    """
    paths = _draw_figures(moth, kin, res, figure_dir, wingstrokes)
    sections = _model_sections(moth, kin, res)
    captions = dict(CAPTIONS)
    if trims:
        trim_secs, trim_caps = _trim_sections(moth, trims, figure_dir, paths)
        sections += trim_secs
        captions.update(trim_caps)
    figs = "".join(figure_html(p, captions.get(n, n)) for n, p in paths.items())
    sections.append(("Figures", figs))
    write_report(
        out, title=f"mothbem report: {moth.name or 'moth'}", sections=sections, notes=notes
    )
    return paths


__all__ = ["CAPTIONS", "build_report", "figure_html", "kinematics_rows", "table", "write_report"]
