"""A self-contained HTML report: morphometrics, kinematics, trim results, powers, figures and
the provenance of it all.

The page embeds its figures (PNG or SVG as base64 data URIs), so one file reads offline; it is
written atomically. A trim that found no zero, or that was interrupted, is unmissable: a banner
opens the page and every heading and caption of its result says NOT TRIMMED (or INTERRUPTED).
The provenance (mothbem version, input files and their sha256, model settings, the trim's
method, bounds and budget) is a section of the page and a JSON block a program can read:
``<script type="application/json" id="provenance">``.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mothbem._util.files import atomic_write_text
from mothbem._util.renamed import renamed
from mothbem.exceptions import InputError
from mothbem.kinematics.series import ANGLES, VARIABLES, Kinematics
from mothbem.provenance import Provenance, model_settings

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
td.bad { background: #fee; }
.banner { background: #b00000; color: #fff; font-weight: bold; font-size: 1.15em;
  padding: 0.8em 1em; margin: 1em 0; border: 3px solid #500; }
.banner.interrupted { background: #7a3e00; border-color: #3d1f00; }
.banner p { margin: 0.3em 0; font-weight: normal; font-size: 0.9em; }
.banner .state { font-size: 1.3em; letter-spacing: 0.05em; }
.banner .diagnosis h3 { margin: 0.5em 0 0.2em; font-size: 1em; }
.banner .diagnosis ul { margin: 0.2em 0; font-weight: normal; font-size: 0.9em; }
code { font-size: 0.9em; }
"""

#: Marks every embedded figure as loaded (``data-loaded="1"``) or not (``"error"``), so that a
#: program rendering the page can tell that each one decoded.
_LOAD_SCRIPT = (
    "<script>document.querySelectorAll('img').forEach(function (i) {"
    " if (i.complete && i.naturalWidth > 0) { i.dataset.loaded = '1'; } });</script>"
)

#: Table rows of the trim quantities, as people write them.
QUANTITY_LABELS = {
    "Fx_over_mg": "F_x/mg (+ forward)",
    "Fz_over_mg": "F_z/mg (+ down)",
    "My_over_mgr2": "M_y/(mg r2) (+ nose up)",
    "n": "n",
    "beta_r": "beta_r",
    "k_L": "k_L",
    "k_D": "k_D",
}

#: What a trim's ``stop_reason`` means.
STOP_REASONS = {
    "n_zeros": "it found the requested number of zeros",
    "max_starts": "it used every start point (max_starts)",
    "max_evaluations": "its evaluation budget ran out (max_evaluations)",
    "max_time": "its time limit ran out (max_time)",
    "interrupted": "it was interrupted (Ctrl-C)",
}

#: Values closer to a bound than this fraction of the bound interval's width are flagged.
NEAR_BOUND = 0.01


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
    *,
    flagged: Iterable[tuple[int, str]] = (),
) -> str:
    """An HTML table of ``rows`` (dicts), columns in ``columns`` order (default: first row's).

    ``flagged`` holds (row index, column) cells drawn with the ``bad`` class and a dagger.
    """
    if not rows:
        return "<p class='note'>(none)</p>"
    cols = list(columns or rows[0].keys())
    bad = set(flagged)
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)

    def cell(i: int, c: str, v: Any) -> str:
        if (i, c) in bad:
            return f"<td class='bad' data-near-bound='1'>{_fmt(v)}&nbsp;&dagger;</td>"
        return f"<td>{_fmt(v)}</td>"

    body = "".join(
        "<tr>" + "".join(cell(i, c, r.get(c, "")) for c in cols) + "</tr>"
        for i, r in enumerate(rows)
    )
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<tr>{head}</tr>{body}</table>"


COEFFS = ("a0", "a1", "a2", "a3", "b1", "b2", "b3")


@renamed(kin="kinematics")
def kinematics_rows(kinematics: Kinematics) -> list[dict[str, Any]]:
    """One row per parameter: mean, p-p and the seven Fourier coefficients, all in the row's
    unit (deg for the angles, m/s for u and w).

    Raises
    ------
    InputError
        ``kinematics`` is not a Kinematics.
    """
    if not isinstance(kinematics, Kinematics):
        raise InputError(
            f"kinematics must be a mothbem.Kinematics, got {type(kinematics).__name__}"
        )
    kin = kinematics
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
        row.update({c: float(x) * k for c, x in zip(COEFFS, kin.coeffs[v])})
        rows.append(row)
    return rows


def figure_html(path: str | os.PathLike[str], caption: str = "") -> str:
    """An embedded figure (data URI) with the file's name as its ``alt`` and ``data-file``.

    The image sets ``data-loaded`` to ``"1"`` when it has loaded and ``"error"`` when it cannot
    be decoded.

    Raises
    ------
    InputError
        ``path`` is not a PNG or SVG file.
    """
    p = Path(path)
    mime = _MIME.get(p.suffix.lower())
    if mime is None:
        raise InputError(f"path: {p.name}: the report embeds PNG or SVG figures only")
    data = base64.b64encode(p.read_bytes()).decode("ascii")
    name = html.escape(p.name)
    return (
        f"<figure><img src='data:{mime};base64,{data}' alt='{name}' data-file='{name}' "
        "onload=\"this.dataset.loaded='1'\" onerror=\"this.dataset.loaded='error'\">"
        f"<figcaption>{html.escape(caption or p.name)}</figcaption></figure>"
    )


def _json_block(data: Mapping[str, Any]) -> str:
    text = json.dumps(data, indent=1, sort_keys=False, allow_nan=False)
    return (
        "<script type='application/json' id='provenance'>"
        + text.replace("</", "<\\/").replace("<!--", "<\\!--")
        + "</script>"
    )


def write_report(
    path: str | os.PathLike[str],
    *,
    title: str,
    sections: Iterable[tuple[str, str]],
    notes: Sequence[str] = (),
    preamble: str = "",
    provenance: Provenance | None = None,
) -> Path:
    """Write the page: ``sections`` are (heading, HTML body) pairs, in order.

    Build the bodies with :func:`table`, :func:`kinematics_rows` and :func:`figure_html`.

    Parameters
    ----------
    path : path-like
        The HTML file (written atomically).
    title : str
        The page's title and first heading.
    sections : iterable of (str, str)
        Headings (escaped here) and HTML bodies.
    notes : sequence of str
        Notes under the title.
    preamble : str
        HTML placed right under the title, before the notes (the NOT TRIMMED banners).
    provenance : Provenance, optional
        Embedded as ``<script type="application/json" id="provenance">``.

    Returns
    -------
    Path
        ``path``.
    """
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        preamble,
        f"<p class='note'>Written by mothbem on {stamp}. Model: the quasi-steady "
        "blade-element model of Aiello, Sikandar et al. (2021), J. R. Soc. Interface 18: "
        "20210632 (supplementary text), as fixed by mothbem's model contract.</p>",
    ]
    parts += [f"<p class='note'>{html.escape(n)}</p>" for n in notes]
    for heading, body in sections:
        parts.append(f"<h2>{html.escape(heading)}</h2>{body}")
    if provenance is not None:
        parts.append(_json_block(provenance.as_dict()))
    parts.append(_LOAD_SCRIPT)
    parts.append("</body></html>")
    p = Path(path)
    atomic_write_text(p, "\n".join(parts))
    return p


# -- trim state -----------------------------------------------------------------------------------


def trim_state(result: Any) -> str:
    """``"TRIMMED"``, ``"NOT TRIMMED"``, ``"INTERRUPTED"`` (a zero found before Ctrl-C) or
    ``"NOT TRIMMED, INTERRUPTED"``."""
    if result.trimmed:
        return "INTERRUPTED" if result.interrupted else "TRIMMED"
    return "NOT TRIMMED, INTERRUPTED" if result.interrupted else "NOT TRIMMED"


def _mark(result: Any) -> str:
    """`` (NOT TRIMMED)`` and the like for headings and captions; empty for a clean trim."""
    state = trim_state(result)
    return "" if state == "TRIMMED" else f" ({state})"


def near_bounds(result: Any, rel: float = NEAR_BOUND) -> dict[str, str]:
    """The free parameters of ``result.best`` within ``rel`` of their bound interval's width of
    a bound: name -> ``"lower"`` or ``"upper"`` (``"lower and upper"`` for an interval narrower
    than that).

    Raises
    ------
    InputError
        ``rel`` is not a number in [0, 0.5).
    """
    if isinstance(rel, bool) or not isinstance(rel, (int, float)) or not 0.0 <= rel < 0.5:
        raise InputError(f"rel must be a number in [0, 0.5), got {rel!r}")
    out = {}
    for name, (lo, hi) in result.bounds.items():
        if name not in result.best.params:
            continue
        x, lo, hi = float(result.best.params[name]), float(lo), float(hi)
        tol = rel * max(hi - lo, 0.0)
        at_lo, at_hi = x - lo <= tol, hi - x <= tol
        if at_lo and at_hi:
            out[name] = "lower and upper"
        elif at_lo:
            out[name] = "lower"
        elif at_hi:
            out[name] = "upper"
    return out


def _param_value(name: str, v: float) -> str:
    from mothbem.equilibrium.bounds import ANGULAR

    if name in ANGULAR:
        return f"{math.degrees(v):.4g} deg"
    return f"{v:.4g}{' Hz' if name == 'n' else ''}"


def _advice_html(result: Any) -> str:
    """The diagnosis' advice (:attr:`TrimResult.suggestions`) as a list under its own heading;
    the state, residuals, stop reason and parameters at a bound are the banner's lines above,
    so they are not repeated. Empty when there is no advice."""
    tips = tuple(getattr(result, "suggestions", ()) or ())
    if not tips:
        return ""
    items = "".join(f"<li>{html.escape(str(t))}</li>" for t in tips)
    return f"<div class='diagnosis'><h3>What to try</h3><ul>{items}</ul></div>"


def banner_html(label: str, result: Any) -> str:
    """The banner of a trim that found no zero or was interrupted (empty for a clean trim):
    its state, best residuals, why the search stopped and the parameters at a bound there."""
    state = trim_state(result)
    if state == "TRIMMED":
        return ""
    e = [float(x) for x in result.best.residuals]
    eps = ", ".join(f"eps{i + 1} = {x:+.3e}" for i, x in enumerate(e))
    why = STOP_REASONS.get(result.stop_reason, result.stop_reason or "unknown")
    at = near_bounds(result)
    lines = [
        f"<span class='state'>{html.escape(state)}</span>: {html.escape(label)}",
        f"<p>Best residuals {eps} (a trim needs every |eps| &le; {result.tol:g}); "
        f"{len(result.zeros)} zero(s) found.</p>",
        f"<p>The search stopped because {html.escape(why)}, after {result.evaluations} "
        f"evaluations and {result.starts} start(s).</p>",
    ]
    if at:
        items = ", ".join(
            f"{html.escape(n)} at its {side} bound ({_param_value(n, result.best.params[n])})"
            for n, side in at.items()
        )
        lines.append(f"<p>At the best point: {items}.</p>")
    else:
        lines.append("<p>No parameter is at a bound at the best point.</p>")
    lines.append(_advice_html(result))
    if not result.trimmed:
        lines.append(
            "<p>Every table and figure of this condition shows the best point found, which is "
            "not an equilibrium.</p>"
        )
    if result.interrupted:
        lines.append("<p>The search was interrupted: its results are those found so far.</p>")
    cls = "banner" if not result.trimmed else "banner interrupted"
    data = " ".join(f"data-eps{i + 1}='{x!r}'" for i, x in enumerate(e))
    return (
        f"<div class='{cls}' role='alert' data-state='{html.escape(state)}' "
        f"data-label='{html.escape(label)}' {data}>" + "".join(lines) + "</div>"
    )


# -- provenance -----------------------------------------------------------------------------------


def _trim_record(result: Any) -> dict[str, Any]:
    return {
        "status": trim_state(result),
        "method": result.method,
        "condition": result.condition,
        "forward_speed_m_s": result.best.kinematics.mean("u"),
        "tol": result.tol,
        "bounds": {k: [float(lo), float(hi)] for k, (lo, hi) in result.bounds.items()},
        "default_bounds": sorted(result.default_bounds),
        "fixed": list(result.fixed),
        "at_bounds": near_bounds(result),
        "zeros_found": len(result.zeros),
        "evaluations": result.evaluations,
        "starts": result.starts,
        "wall_time_s": result.wall_time,
        "stop_reason": result.stop_reason,
        "interrupted": bool(result.interrupted),
        "solver_options": getattr(result, "solver", None),
        "best_residuals": [float(x) for x in result.best.residuals],
        "k_L": result.best.k_L,
        "k_D": result.best.k_D,
    }


def _excluded_record(w: Any) -> dict[str, Any]:
    return {
        "source": w.source,
        "wingstroke": w.index,
        "t0_s": w.t0,
        "frames": list(w.frames),
        "reasons": list(w.reasons),
    }


def report_provenance(
    moth: Any,
    kin: Kinematics,
    res: Any,
    *,
    trims: Mapping[str, Any] | None = None,
    provenance: Provenance | None = None,
    options: Any = None,
    constants: Any = None,
    excluded: Sequence[Any] = (),
) -> Provenance:
    """The report's provenance: ``provenance`` (input files...) with the model's settings, the
    flight speed, every trim's method, bounds and budget, and the excluded wingstrokes added
    (settings already in ``provenance`` are kept); its status "not trimmed" when a trim found
    no zero, "interrupted" when one was interrupted."""
    from mothbem.conventions.constants import Constants
    from mothbem.model.evaluation import ModelOptions

    prov = provenance if provenance is not None else Provenance()
    settings = model_settings(
        moth,
        options if options is not None else ModelOptions(),
        constants if constants is not None else Constants(),
        n_samples=res.n_samples,
        k_L=res.k_L,
        k_D=res.k_D,
        flight_speed="recorded",
    )
    settings["kinematics"] = kin.name
    settings["recorded_forward_speed_m_s"] = kin.mean("u")
    if trims:
        settings["trims"] = {label: _trim_record(t) for label, t in trims.items()}
    settings["excluded_wingstrokes"] = [_excluded_record(w) for w in excluded]
    prov = prov.with_settings(**{k: v for k, v in settings.items() if k not in prov.settings})
    if trims and not all(t.trimmed for t in trims.values()):
        prov = prov.with_status("not trimmed")
    elif trims and any(t.interrupted for t in trims.values()):
        prov = prov.with_status("interrupted")
    return prov


def _flat(prefix: str, x: Any) -> list[tuple[str, Any]]:
    if isinstance(x, Mapping):
        out: list[tuple[str, Any]] = []
        for k, v in x.items():
            out += _flat(f"{prefix}.{k}" if prefix else str(k), v)
        return out
    if isinstance(x, list):
        return [(prefix, ", ".join(_fmt(v) for v in x) if x else "(none)")]
    return [(prefix, x)]


def _bounds_table(label: str, bounds: Mapping[str, Any], at: Mapping[str, str]) -> str:
    from mothbem.equilibrium.bounds import ANGULAR

    rows, flagged = [], []
    for name, (lo, hi) in bounds.items():
        k, unit = (
            (math.degrees(1.0), "deg") if name in ANGULAR else (1.0, "Hz" if name == "n" else "1")
        )
        rows.append(
            {
                "parameter": name,
                "unit": unit,
                "lower": float(lo) * k,
                "upper": float(hi) * k,
                "at a bound at the result": at.get(name, "no"),
            }
        )
        if name in at:
            flagged.append((len(rows) - 1, "at a bound at the result"))
    return table(rows, caption=f"Bounds of the trim search, {label}", flagged=flagged)


def _provenance_section(prov: Provenance) -> str:
    d = prov.as_dict()
    head = table(
        [
            {"item": "mothbem version", "value": d["mothbem"]},
            {"item": "created (UTC)", "value": d["created"]},
            {"item": "status", "value": d["status"]},
        ]
    )
    inputs = table(
        [{"input file": i["path"], "sha256": i["sha256"]} for i in d["inputs"]],
        caption="Input files",
    )
    settings = {
        k: v for k, v in d["settings"].items() if k not in ("trims", "excluded_wingstrokes")
    }
    rows = [{"setting": k, "value": v} for k, v in _flat("", settings)]
    parts = [head, inputs, table(rows, caption="Model settings")]
    for label, rec in (d["settings"].get("trims") or {}).items():
        bounds, at = rec.get("bounds", {}), rec.get("at_bounds", {})
        rec = {k: v for k, v in rec.items() if k not in ("bounds", "at_bounds")}
        rows = [{"setting": k, "value": v} for k, v in _flat("", rec)]
        parts.append(table(rows, caption=f"Trim search, {label}"))
        parts.append(_bounds_table(label, bounds, at))
    parts.append(
        "<p class='note'>The same record, as JSON, is in this page's "
        '<code>&lt;script type="application/json" id="provenance"&gt;</code> block.</p>'
    )
    return "".join(parts)


# -- sections -------------------------------------------------------------------------------------


#: Captions of the report's standard figures.
CAPTIONS = {
    "wing.png": "The combined wing, its strips, pitching axis and quarter chord",
    "kinematics.png": "Kinematics over one wingstroke (thin: single wingstrokes, bold: mean)",
    "segmentation.png": "Wingstroke segmentation: phi per frame, wingstroke onsets (dotted) and "
    "excluded wingstrokes (shaded, with their reasons)",
    "forces.png": "Aerodynamic force components, normalised by weight",
    "aero_inertial.png": "Aerodynamic (solid) and inertial (dashed) force",
    "moment_power.png": "Pitching moment about the centre of mass (N m, + nose up) and "
    "aerodynamic and inertial power (W)",
}


def _speed(kin: Kinematics) -> str:
    return f"u = {kin.mean('u'):.3g} m/s"


def _figure_title(kin: Kinematics, k_L: float, k_D: float, extra: str = "") -> str:
    return f"{kin.name or 'kinematics'}{extra}, {_speed(kin)}, k_L = {k_L:.3f}, k_D = {k_D:.3f}"


def _draw_figures(
    moth: Any,
    kin: Kinematics,
    res: Any,
    figure_dir: Path,
    wingstrokes: Sequence[Any],
    recordings: Sequence[Any],
) -> dict[str, Path]:
    from mothbem.output import figures

    title = _figure_title(kin, res.k_L, res.k_D)
    figs = {
        "wing.png": lambda p: figures.plot_wing(moth.wing, path=p),
        "kinematics.png": lambda p: figures.plot_kinematics(
            kin, wingstrokes, path=p, title=f"{kin.name or 'kinematics'}, {_speed(kin)}"
        ),
        "forces.png": lambda p: figures.plot_forces(res, path=p, title=title),
        "aero_inertial.png": lambda p: figures.plot_aero_inertial(res, path=p, title=title),
        "moment_power.png": lambda p: figures.plot_moment_power(res, path=p, title=title),
    }
    drawable = [s for s in recordings if getattr(s, "series", None) is not None]
    if drawable:
        figs["segmentation.png"] = lambda p: figures.plot_segmentation(drawable, path=p)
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
        if not isinstance(v, (dict, str))
    ]
    caption = (
        f"{kin.name or 'kinematics'}: n = {kin.n:.4g} Hz, beta_r = "
        f"{math.degrees(kin.beta_r):.4g} deg, recorded mean forward speed u (a0) = "
        f"{kin.mean('u'):.4g} m/s; mean, p-p and Fourier coefficients in the unit shown"
    )
    eval_rows = [
        {"quantity": QUANTITY_LABELS["Fx_over_mg"], "value": res.residuals[0]},
        {"quantity": QUANTITY_LABELS["Fz_over_mg"], "value": res.residuals[1] - 1.0},
        {"quantity": QUANTITY_LABELS["My_over_mgr2"], "value": res.residuals[2]},
    ]
    eval_rows += [{"quantity": f"P {k} (W/kg)", "value": v} for k, v in res.power.per_kg.items()]
    return [
        ("Morphometrics", table(mrows)),
        ("Kinematics", table(kinematics_rows(kin), caption=caption)),
        (f"Evaluation (k_L = {res.k_L:.3f}, k_D = {res.k_D:.3f})", table(eval_rows)),
    ]


def _trim_table_html(trims: Mapping[str, Any]) -> str:
    """The Table S4-style trim table with people's labels, each cell within 1 % of a bound
    flagged, and a status row."""
    from mothbem.equilibrium import trim_table

    tab = trim_table(dict(trims))
    labels = list(trims)
    near = {lab: near_bounds(t) for lab, t in trims.items()}
    rows: list[dict[str, Any]] = [
        {"quantity": "status", **{lab: trim_state(t) for lab, t in trims.items()}}
    ]
    flagged = []
    for q, u in zip(tab.quantities, tab.units):
        name = QUANTITY_LABELS.get(q, q.replace("_mean", " mean").replace("_pp", " p-p"))
        if u != "1":
            name = f"{name} ({u})"
        rows.append({"quantity": name, **{lab: tab[q, lab] for lab in labels}})
        flagged += [(len(rows) - 1, lab) for lab in labels if q in near[lab]]
    notes = []
    if flagged:  # the dagger's footnote only where a cell carries one
        notes.append(
            f"<span class='bad'>&dagger;</span> within {100 * NEAR_BOUND:g} % of the bound "
            "interval's width of a bound of the search."
        )
    if not all(t.trimmed for t in trims.values()):
        notes.append("A column that did not trim holds its best point (NOT TRIMMED).")
    legend = f"<p class='note'>{' '.join(notes)}</p>" if notes else ""
    return table(rows, ["quantity", *labels], flagged=flagged) + legend


def _trim_sections(
    moth: Any,
    kin: Kinematics,
    trims: Mapping[str, Any],
    figure_dir: Path,
    paths: dict[str, Path],
    options: Any,
    constants: Any,
) -> tuple[list[tuple[str, str]], dict[str, str]]:
    """The trim table, and per condition the trimmed kinematics, their power and their figures
    (added to ``paths``); returns the sections and the new figures' captions."""
    from mothbem.model.evaluation import evaluate
    from mothbem.output import figures

    failed = [lab for lab, t in trims.items() if not t.trimmed]
    stopped = [lab for lab, t in trims.items() if t.interrupted]
    head = "Trim search"
    if failed:
        head += f" (NOT TRIMMED: {', '.join(failed)})"
    elif stopped:
        head += f" (INTERRUPTED: {', '.join(stopped)})"
    sections = [(head, _trim_table_html(trims))]
    captions = {}
    for label, t in trims.items():
        mark = _mark(t)
        best = t.best
        tres = evaluate(
            moth, best.kinematics, k_L=best.k_L, k_D=best.k_D, options=options, constants=constants
        )
        safe = "".join(ch if ch.isalnum() else "_" for ch in label)
        what = "the trimmed kinematics" if t.trimmed else "the best point found"
        shown = best.kinematics.replace(name=f"{kin.name or 'kinematics'}: {what}")
        title = _figure_title(shown, best.k_L, best.k_D, f", {label}{mark}")
        best_label = "trimmed" if not mark else f"best point{mark}"
        names = {
            "forces": f"trimmed_forces_{safe}.png",
            "moment": f"trimmed_moment_power_{safe}.png",
            "kin": f"kinematics_comparison_{safe}.png",
        }
        for name in names.values():
            paths[name] = figure_dir / name
        figures.plot_forces(tres, path=paths[names["forces"]], title=title)
        figures.plot_moment_power(tres, path=paths[names["moment"]], title=title)
        figures.plot_kinematics_comparison(
            kin,
            best.kinematics,
            path=paths[names["kin"]],
            title=title,
            labels=("recorded", best_label),
        )
        captions[names["forces"]] = f"Force components of {what}, {label}{mark}"
        captions[names["moment"]] = (
            f"Pitching moment (+ nose up) and power of {what}, {label}{mark}"
        )
        captions[names["kin"]] = f"Recorded (dashed) and {what} (solid), {label}{mark}"
        speed = (
            f"<p class='note'>Flight speed: {html.escape(label)}, mean forward speed "
            f"{_speed(best.kinematics)}.</p>"
        )
        assert tres.power is not None  # a moth's evaluation has its power
        pr = [{"quantity": f"P {k} (W/kg)", "value": v} for k, v in tres.power.per_kg.items()]
        if t.trimmed:
            kin_head, pow_head = f"Trimmed kinematics, {label}", f"Power, trimmed at {label}"
        else:
            kin_head = f"Kinematics at the best point found, {label}{mark}"
            pow_head = f"Power at the best point found, {label}{mark}"
        if t.trimmed and mark:
            kin_head, pow_head = kin_head + mark, pow_head + mark
        sections.append((kin_head, speed + table(kinematics_rows(best.kinematics))))
        sections.append((pow_head, table(pr)))
    return sections, captions


def _excluded_section(excluded: Sequence[Any], recordings: Sequence[Any]) -> str:
    if not excluded and not recordings:
        return (
            "<p class='note'>The kinematics were not extracted here (a kinematics file or a "
            "bundled table): the wingstrokes they were averaged from, and any excluded ones, "
            "are not known to this report.</p>"
        )
    rows = [
        {
            "recording": w.source,
            "wingstroke": w.index,
            "t0 (s)": w.t0,
            "frames": f"{w.frames[0]}-{w.frames[1]}",
            "reasons": "; ".join(w.reasons) or "(none given)",
        }
        for w in excluded
    ]
    note = ""
    pooled = [s.name for s in recordings if getattr(s, "series", None) is None]
    if pooled:
        note = (
            "<p class='note'>No segmentation figure for "
            + html.escape(", ".join(pooled))
            + ": a pooled KinematicsSet keeps no per-frame series.</p>"
        )
    return table(rows) + note


def stability_sections(
    stabilities: Mapping[str, Any], figure_dir: Path
) -> tuple[list[tuple[str, str]], dict[str, Path], dict[str, str]]:
    """The report's flight-dynamics section (docs/dynamics.md): per point, its modes, its
    derivatives and how they were taken, its inertia (and whether estimated), the residuals
    when it is not an equilibrium, and its eigenvalue figure.

    Parameters
    ----------
    stabilities : mapping of str to Stability
        By label ("recorded speed", "2 m/s").
    figure_dir : Path
        Where the figures are drawn.

    Returns
    -------
    sections : list of (str, str)
        ``(title, html)`` pairs.
    figures : dict of str to Path
        The figures, by file name.
    captions : dict of str to str
        Their captions, by file name.
    """
    sections: list[tuple[str, str]] = []
    paths: dict[str, Path] = {}
    captions: dict[str, str] = {}
    for i, (label, st) in enumerate(stabilities.items()):
        modes = st.table("modes").reset_index()
        keep = ["mode", "kind", "real_1_s", "imag_1_s", "period_s", "period_wingbeats"]
        keep += ["time_to_half_s", "time_to_half_wingbeats", "time_to_double_s"]
        keep += ["time_to_double_wingbeats"]
        der = st.table("derivatives").reset_index()
        inertia = st.inertia
        how = "estimated (ellipsoidal body + strips)" if inertia.estimated else "from the moth"
        notes = [
            f"mass {inertia.mass * 1e3:.4g} g; I_yy {inertia.I_yy:.4g} kg m^2, {how}; "
            f"controllability rank {st.controllable} of {len(st.states)}",
            f"lateral modes: {st.lateral_note}",
        ]
        if not st.equilibrium:
            eps = ", ".join(f"{e:+.3g}" for e in st.residuals)
            notes.insert(0, f"NOT an equilibrium: residuals eps = {eps}")
        html = "".join(f"<p>{n}</p>" for n in notes)
        html += table(modes[keep].to_dict("records"), caption="modes (1/s, s, wingbeats)")
        html += table(
            der.to_dict("records"),
            caption="stability derivatives: dimensional (SI) and non-dimensional "
            "(Sun & Xiong 2005's normalisation, docs/dynamics.md)",
        )
        sections.append((f"Flight dynamics at {label}", html))
        name = f"stability_{i}.png"
        paths[name] = figure_dir / name
        st.plot(paths[name])
        captions[name] = f"eigenvalues and mode shapes at {label}"
    return sections, paths, captions


def _view_section(moth: Any, kin: Kinematics, res: Any, options: Any, constants: Any) -> str:
    """The interactive 3-D view of the wingstroke (:mod:`mothbem.output.view3d`)."""
    from mothbem.geometry.morphology import Moth
    from mothbem.output.view3d import wingstroke_section

    if not isinstance(moth, Moth):
        return "<p class='note'>No 3-D view: it needs a moth with a body.</p>"
    k_L, k_D = getattr(res, "k_L", 1.0), getattr(res, "k_D", 1.0)
    return wingstroke_section(moth, kin, k_L, k_D, options=options, constants=constants)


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
    provenance: Provenance | None = None,
    excluded: Sequence[Any] | None = None,
    recordings: Sequence[Any] = (),
    options: Any = None,
    constants: Any = None,
    stability: Mapping[str, Any] | None = None,
) -> dict[str, Path]:
    """The whole report of one moth: figures into ``figure_dir``, one HTML page at ``out``.

    Parameters
    ----------
    out : Path
        The HTML file (written atomically).
    moth
        The moth, its kinematics and their :class:`~mothbem.model.results.EvaluationResult`.
    kin
        The moth, its kinematics and their :class:`~mothbem.model.results.EvaluationResult`.
    res
        The moth, its kinematics and their :class:`~mothbem.model.results.EvaluationResult`.
    trims : mapping of str to TrimResult, optional
        Trim results by condition label ("recorded speed", "2 m/s"). One that found no zero
        (or was interrupted) opens the page with a NOT TRIMMED (INTERRUPTED) banner.
    figure_dir : Path
        Where the figures are drawn (PNG) before they are embedded (its path is not written
        into the page).
    wingstrokes : sequence of Kinematics
        Single wingstrokes drawn under the mean in the kinematics figure.
    notes : sequence of str
        Notes printed under the title.
    provenance : Provenance, optional
        What produced the inputs (files and their sha256...); the report adds the model's
        settings, the trims' and the excluded wingstrokes (:func:`report_provenance`).
    excluded : sequence of Wingstroke, optional
        Wingstrokes the extraction excluded, listed with their reasons (default: those of
        ``recordings``).
    recordings : sequence of KinematicsSet
        The extraction's sets of single recordings: their segmentation is drawn.
    options : ModelOptions, optional
        The model's settings (defaults: ``ModelOptions()``, ``Constants()``), used for the
        trimmed kinematics' evaluation and recorded in the provenance.
    constants : Constants, optional
        The model's settings (defaults: ``ModelOptions()``, ``Constants()``), used for the
        trimmed kinematics' evaluation and recorded in the provenance.
    stability : mapping of str to Stability, optional
        Flight-dynamics results by label: a section each (:func:`stability_sections`).

    Returns
    -------
    dict of str to Path
        The figures, by file name.

    Raises
    ------
    InputError
        ``kin`` is not a Kinematics, ``provenance`` is not a Provenance, or a figure cannot be
        embedded (not PNG or SVG).
    """
    if not isinstance(kin, Kinematics):
        raise InputError(f"kin must be a mothbem.Kinematics, got {type(kin).__name__}")
    if provenance is not None and not isinstance(provenance, Provenance):
        raise InputError(
            f"provenance must be a mothbem.provenance.Provenance, got {type(provenance).__name__}"
        )
    recordings = list(recordings)
    if excluded is None:
        excluded = [w for s in recordings for w in s.excluded]
    trims = dict(trims or {})
    prov = report_provenance(
        moth,
        kin,
        res,
        trims=trims,
        provenance=provenance,
        options=options,
        constants=constants,
        excluded=excluded,
    )
    paths = _draw_figures(moth, kin, res, figure_dir, wingstrokes, recordings)
    sections = _model_sections(moth, kin, res)
    captions = dict(CAPTIONS)
    if trims:
        trim_secs, trim_caps = _trim_sections(
            moth, kin, trims, figure_dir, paths, options, constants
        )
        sections += trim_secs
        captions.update(trim_caps)
    if stability:
        dyn_secs, dyn_paths, dyn_caps = stability_sections(stability, figure_dir)
        sections += dyn_secs
        paths.update(dyn_paths)
        captions.update(dyn_caps)
    sections.append(("The wingstroke in 3-D", _view_section(moth, kin, res, options, constants)))
    sections.append(("Excluded wingstrokes", _excluded_section(excluded, recordings)))
    figs = "".join(figure_html(p, captions.get(n, n)) for n, p in paths.items())
    sections.append(("Figures", figs))
    sections.append(("Provenance", _provenance_section(prov)))
    banners = "".join(banner_html(label, t) for label, t in trims.items())
    marks = sorted({trim_state(t) for t in trims.values()} - {"TRIMMED"})
    title = f"mothbem report: {moth.name or 'moth'}" + (f" ({', '.join(marks)})" if marks else "")
    write_report(
        out, title=title, sections=sections, notes=notes, preamble=banners, provenance=prov
    )
    return paths


__all__ = [
    "CAPTIONS",
    "COEFFS",
    "NEAR_BOUND",
    "QUANTITY_LABELS",
    "STOP_REASONS",
    "banner_html",
    "build_report",
    "figure_html",
    "kinematics_rows",
    "near_bounds",
    "stability_sections",
    "report_provenance",
    "table",
    "trim_state",
    "write_report",
]
