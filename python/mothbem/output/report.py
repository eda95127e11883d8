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

from mothbem._util.files import atomic_write_text as _atomic_write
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
    _atomic_write(p, "\n".join(parts))
    return p


__all__ = ["table", "kinematics_rows", "figure_html", "write_report"]
