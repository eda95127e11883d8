"""The mothbem command line: from landmarks to trimmed forces and power.

Subcommands follow the analysis: kinematics (landmark CSVs to per-wingstroke and mean
kinematics), evaluate (a moth and kinematics to forces, moments and power), trim
(equilibrium search, one moth or many, recorded speed and/or a set speed), configure
(swap wing shape, size, kinematics, frequency, stroke plane between two moths), plot,
report, species (what is bundled) and demo (all of it on the bundled example).

Exit codes: 0 success; 1 the job ran but its answer is negative (a trim that found no
equilibrium); 2 bad input or usage (one line on stderr, nothing written); 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

EXIT_OK, EXIT_NEGATIVE, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


class CliError(Exception):
    """A user error: reported as one line on stderr, exit code 2."""


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def _check_writable(path: Path) -> None:
    parent = path.resolve().parent
    if not parent.is_dir():
        raise CliError(f"{path}: cannot write: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise CliError(f"{path}: cannot write: folder {parent} is not writable")
    if path.is_dir():
        raise CliError(f"{path}: cannot write: it is a folder")


def _atomic_text(path: Path, text: str) -> None:
    from mothbem._util.files import atomic_write_text as _atomic_write

    _check_writable(path)
    _atomic_write(path, text)


def _write_rows_csv(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    import csv
    import io

    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None else v) for k, v in _jsonable(r).items()})
    _atomic_text(path, buf.getvalue())


def _emit(
    args: argparse.Namespace, payload: Any, rows: Sequence[dict[str, Any]] | None, text: str
) -> None:
    """Print JSON (``--json``), write rows to ``--out`` CSV, or print the text summary."""
    out = getattr(args, "out", None)
    if out is not None and rows is not None:
        _write_rows_csv(Path(out), rows)
    if getattr(args, "json", False):
        print(json.dumps(_jsonable(payload), indent=2))
    else:
        print(text)
        if out is not None and rows is not None:
            print(f"wrote {out}")


def _check_dir_target(target: Path) -> Path:
    """Raise CliError unless ``target`` can be made or filled as a folder; returns its parent."""
    parent = target.resolve().parent
    if not parent.is_dir():
        raise CliError(f"{target}: cannot write: folder {parent} does not exist")
    if target.exists() and not target.is_dir():
        raise CliError(f"{target}: cannot write: it exists and is not a folder")
    if not os.access(parent, os.W_OK) or (target.is_dir() and not os.access(target, os.W_OK)):
        raise CliError(f"{target}: cannot write: not writable")
    return parent


@contextmanager
def _staged_dir(target: Path) -> Iterator[Path]:
    """Write a folder's files into a temporary sibling, then move them in only on success."""
    target = Path(target)
    parent = _check_dir_target(target)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    try:
        yield stage
        target.mkdir(exist_ok=True)
        for item in sorted(stage.iterdir()):
            dest = target / item.name
            if dest.is_dir():
                shutil.rmtree(dest)
            os.replace(item, dest)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _moth(path: str) -> Any:
    from mothbem.io.moth_file import read_moth

    return read_moth(path)


def _kinematics(args: argparse.Namespace) -> tuple[Any, dict | None]:
    """The kinematics of --kinematics FILE or --species CODE [--trimmed]."""
    from mothbem.io.kinematics_file import read_kinematics
    from mothbem.reference.tables import table_s4_kinematics, table_s6_kinematics

    kfile = getattr(args, "kinematics", None)
    code = getattr(args, "species", None)
    if (kfile is None) == (code is None):
        raise CliError("give the kinematics as --kinematics FILE or --species CODE (one of them)")
    if kfile is not None:
        return read_kinematics(kfile)
    assert code is not None  # exactly one of the two was given
    kin = (
        table_s4_kinematics(code) if getattr(args, "trimmed", False) else table_s6_kinematics(code)
    )
    return kin, None


def _apply_speed(kin: Any, speed: float | None) -> Any:
    return kin if speed is None else kin.with_forward_speed(speed)


def cmd_species(args: argparse.Namespace) -> int:
    from mothbem.reference.tables import species, table_s4, table_s5

    rows = []
    for code, row in species().items():
        s4 = table_s4(code)
        rows.append(
            {
                "code": code,
                "species": row["species"],
                "family": row["family"],
                "n_Hz": s4["n"],
                "k_L": s4["k_L"],
                "k_D": s4["k_D"],
                "My_over_mgr2": s4["My_over_mgr2"],
                "inertial_power_W_per_kg": table_s5(code),
            }
        )
    text = "\n".join(
        f"{r['code']}  {r['species']:<24} {r['family']:<12} n={r['n_Hz']:7.3f} Hz"
        f"  k_L={r['k_L']:.3f} k_D={r['k_D']:.3f}  |P_inr|/m={r['inertial_power_W_per_kg']}"
        " W/kg"
        for r in rows
    )
    text += (
        "\nBundled: Tables S4, S5, S6 of Aiello, Sikandar et al. (2021). Their morphology "
        "(Tables S2-S3) is not in the supplement and is not bundled."
    )
    _emit(args, rows, rows, text)
    return EXIT_OK


def _evaluation_payload(moth: Any, kin: Any, res: Any) -> dict[str, Any]:
    return {
        "moth": moth.name,
        "kinematics": kin.name,
        "k_L": res.k_L,
        "k_D": res.k_D,
        "n_samples": res.n_samples,
        "weight_N": res.weight,
        "force_mean_N": res.force_mean,
        "moment_mean_Nm": res.moment_mean,
        "force_over_weight": res.force_mean / res.weight,
        "residuals": res.residuals,
        "components": {
            k: {"force_mean_N": c.force_mean, "moment_mean_Nm": c.moment_mean}
            for k, c in res.components.items()
        },
        "mean_abs_inertial_power_W": res.mean_abs_inertial_power,
        "power_W": res.power.as_dict(),
        "induced_speed_m_s": res.power.induced_speed,
        "reynolds": res.power.reynolds,
    }


def _evaluation_text(res: Any) -> str:
    f = res.force_mean / res.weight
    p = res.power
    return (
        f"mean force / weight (x fwd, z down): Fx={f[0]:+.4f} Fy={f[1]:+.4f} Fz={f[2]:+.4f}\n"
        f"residuals (eps1, eps2, eps3): {res.residuals[0]:+.4f} {res.residuals[1]:+.4f} "
        f"{res.residuals[2]:+.4f}\n"
        "power (W/kg of total mass): "
        + ", ".join(f"{k}={v:.2f}" for k, v in p.per_kg.items())
        + f"\ninduced speed {p.induced_speed:.3f} m/s, Re {p.reynolds:.0f}"
    )


def cmd_evaluate(args: argparse.Namespace) -> int:
    from mothbem.model.evaluation import evaluate

    moth = _moth(args.moth)
    kin, _ = _kinematics(args)
    kin = _apply_speed(kin, args.speed)
    res = evaluate(moth, kin, k_L=args.k_L, k_D=args.k_D, n_samples=args.n_samples)
    payload = _evaluation_payload(moth, kin, res)
    rows = [
        {
            "t_s": t,
            "Fx_N": f[0],
            "Fz_N": f[2],
            "My_Nm": m[1],
            "Fx_inertial_N": fi[0],
            "Fz_inertial_N": fi[2],
            "P_inertial_W": pi,
        }
        for t, f, m, fi, pi in zip(
            res.t, res.force, res.moment, res.inertial_force, res.inertial_power
        )
    ]
    _emit(args, payload, rows, f"{moth!r}\n{kin!r}\n{_evaluation_text(res)}")
    return EXIT_OK


def _bounds_arg(path: str | None, from_kin: dict | None) -> dict | None:
    if path is None:
        return from_kin
    from mothbem.io.kinematics_file import read_kinematics

    _, b = read_kinematics(path)
    if b is None:
        raise CliError(f"{path}: has no [bounds] table")
    return b


def _conditions(args: argparse.Namespace) -> list[Any]:
    out: list[Any] = []
    for c in args.condition or ["recorded"]:
        if c == "recorded":
            out.append("recorded")
        else:
            try:
                out.append(float(c))
            except ValueError:
                raise CliError(f"--condition must be 'recorded' or a speed in m/s, got {c!r}")
    return out


def cmd_trim(args: argparse.Namespace) -> int:
    from mothbem.equilibrium.search import trim, trim_table

    if args.kinematics and len(args.kinematics) != len(args.moth):
        raise CliError(
            f"{len(args.moth)} moth file(s) but {len(args.kinematics)} "
            "--kinematics file(s): give one per moth"
        )
    if args.species and len(args.moth) != 1:
        raise CliError("--species goes with one moth file")
    if args.save_kinematics:
        _check_dir_target(Path(args.save_kinematics))  # before the search and --out
    cases = []
    for i, mpath in enumerate(args.moth):
        moth = _moth(mpath)
        if args.kinematics:
            from mothbem.io.kinematics_file import read_kinematics

            kin, b = read_kinematics(args.kinematics[i])
        else:
            ns = argparse.Namespace(kinematics=None, species=args.species, trimmed=False)
            kin, b = _kinematics(ns)
        cases.append((moth.name or Path(mpath).stem, moth, kin, _bounds_arg(args.bounds, b)))
    results = {}
    for label, moth, kin, bounds in cases:
        for cond in _conditions(args):
            key = f"{label} ({cond if cond == 'recorded' else f'{cond:g} m/s'})"
            results[key] = trim(
                moth,
                kin,
                bounds=bounds,
                condition=cond,
                n_zeros=args.n_zeros,
                seed=args.seed,
                method=args.method,
                progress=not args.json and sys.stderr.isatty(),
            )
    table = trim_table(results)
    rows = [dict(r) for r in _table_rows(table)]
    payload = {k: _trim_payload(r) for k, r in results.items()}
    text = "\n".join(repr(r) for r in results.values())
    _emit(args, payload, rows, text)
    if args.save_kinematics:
        with _staged_dir(Path(args.save_kinematics)) as stage:
            from mothbem.io.kinematics_file import write_kinematics

            for k, r in results.items():
                safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in k)
                write_kinematics(
                    r.best.kinematics,
                    stage / f"{safe}.toml",
                    meta={"k_L": r.best.k_L, "k_D": r.best.k_D, "trimmed": bool(r.trimmed)},
                )
    return EXIT_OK if all(r.trimmed for r in results.values()) else EXIT_NEGATIVE


def _table_rows(table: Any) -> list[dict[str, Any]]:
    """Rows of a trim table as dicts (one per moth and condition)."""
    if hasattr(table, "rows"):
        rows = table.rows() if callable(table.rows) else table.rows
        return [dict(r) for r in rows]
    return [dict(r) for r in table]


def _trim_payload(r: Any) -> dict[str, Any]:
    return {
        "trimmed": bool(r.trimmed),
        "residuals": r.best.residuals,
        "k_L": r.best.k_L,
        "k_D": r.best.k_D,
        "params": r.best.params,
        "zeros": len(r.zeros),
        "evaluations": r.evaluations,
        "wall_time_s": r.wall_time,
    }


def cmd_configure(args: argparse.Namespace) -> int:
    from mothbem.configurations import PARTS, compare
    from mothbem.io.kinematics_file import read_kinematics
    from mothbem.output.figures import plot_configurations

    base = (_moth(args.base_moth), read_kinematics(args.base_kinematics)[0])
    donor = (_moth(args.donor_moth), read_kinematics(args.donor_kinematics)[0])
    swaps = [tuple(s.split("+")) for s in (args.swap or [])]
    for s in swaps:
        for part in s:
            if part not in PARTS:
                raise CliError(f"--swap: unknown part {part!r}; parts: {', '.join(PARTS)}")
    if args.plot:
        _check_writable(Path(args.plot))
    results, rows = compare(base, donor, swaps, n_samples=args.n_samples)
    if args.plot:
        plot_configurations(results, path=args.plot)
    text = "\n".join(
        f"{r['configuration']:<40} Fx/mg={r['Fx_over_mg']:+.4f} "
        f"Fz/mg={r['Fz_over_mg']:+.4f} My/mgr2={r['My_over_mgr2']:+.4f} "
        f"P_total={r['P_total_per_kg']:.2f} W/kg"
        for r in rows
    )
    _emit(args, rows, rows, text)
    return EXIT_OK


def cmd_kinematics(args: argparse.Namespace) -> int:
    from mothbem.io.kinematics_file import write_kinematics
    from mothbem.io.landmarks import read_landmarks
    from mothbem.kinematics.extract import average_kinematics, extract_kinematics

    columns = _columns(args.columns)
    wind = _vector("--wind", args.wind)
    gravity = _vector("--gravity", args.gravity) if args.gravity else None
    sets = []
    for path in args.csv:
        tracks = read_landmarks(
            path, columns, fps=args.fps, unit=args.unit, wind=wind, gravity=gravity
        )
        sets.append(extract_kinematics(tracks, smoothing=args.smoothing))
    species = sets[0] if len(sets) == 1 else average_kinematics(sets, name=args.name)
    with _staged_dir(Path(args.out_dir)) as stage:
        for s in sets:
            s.to_csv(stage / f"{Path(s.name).stem}_wingstrokes.csv")
        write_kinematics(
            species.mean,
            stage / "kinematics.toml",
            bounds=species.bounds,
            meta={
                "sources": list(species.sources),
                "wingstrokes_kept": len(species.wingstrokes),
                "wingstrokes_excluded": len(species.excluded),
            },
        )
    payload = {
        "mean": species.mean.coeffs,
        "n": species.mean.n,
        "beta_r": species.mean.beta_r,
        "bounds": species.bounds,
        "kept": len(species.wingstrokes),
        "excluded": [
            {"wingstroke": w.index, "source": w.source, "reasons": w.reasons}
            for w in species.excluded
        ],
    }
    text = f"{species!r}\n" + "".join(
        f"excluded #{w.index} ({w.source}): {'; '.join(w.reasons)}\n" for w in species.excluded
    )
    text += f"wrote {args.out_dir}/kinematics.toml and the per-wingstroke tables"
    _emit(args, payload, None, text)
    return EXIT_OK


def _vector(flag: str, text: str) -> tuple[float, float, float]:
    try:
        parts = [float(x) for x in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) != 3:
        raise CliError(f"{flag} must be three numbers 'x,y,z', got {text!r}")
    return parts[0], parts[1], parts[2]


def _columns(spec: str) -> dict[str, Any]:
    """--columns: a JSON/TOML file, or 'role=name,...' with plumb=name1;name2."""
    p = Path(spec)
    if p.suffix.lower() in (".json", ".toml"):
        if not p.is_file():
            raise CliError(f"{p}: no such columns file")
        import tomllib

        text = p.read_text(encoding="utf-8")
        try:
            data = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
        except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
            raise CliError(f"{p}: cannot parse the columns file ({exc})")
        return dict(data.get("columns", data))
    out: dict[str, Any] = {}
    for item in spec.split(","):
        if "=" not in item:
            raise CliError(f"--columns: expected role=name, got {item!r}")
        role, name = (s.strip() for s in item.split("=", 1))
        out[role] = name.split(";") if role == "plumb" else name
    return out


def cmd_plot(args: argparse.Namespace) -> int:
    from mothbem.model.evaluation import evaluate
    from mothbem.output import figures

    _check_writable(Path(args.output))
    if args.what == "wing":
        from mothbem.io.moth_file import read_moth_geometry

        moth, geom = read_moth_geometry(args.moth)
        figures.plot_wing(geom if geom is not None else moth.wing, path=args.output)
    elif args.what == "kinematics":
        kin, _ = _kinematics(args)
        figures.plot_kinematics(kin, path=args.output)
    else:
        moth = _moth(args.moth)
        kin, _ = _kinematics(args)
        res = evaluate(moth, _apply_speed(kin, args.speed), k_L=args.k_L, k_D=args.k_D)
        fn = figures.plot_forces if args.what == "forces" else figures.plot_aero_inertial
        fn(res, path=args.output)
    print(f"wrote {args.output}")
    return EXIT_OK


def cmd_report(args: argparse.Namespace) -> int:
    from mothbem.model.evaluation import evaluate

    moth = _moth(args.moth)
    kin, bounds = _kinematics(args)
    out = Path(args.output)
    _check_writable(out)
    trims = {}
    if args.trim:
        from mothbem.equilibrium.search import trim

        for cond in _conditions(args):
            label = "recorded speed" if cond == "recorded" else f"{cond:g} m/s"
            trims[label] = trim(
                moth,
                kin,
                bounds=bounds,
                condition=cond,
                seed=args.seed,
                progress=sys.stderr.isatty(),
            )
    res = evaluate(moth, kin, k_L=args.k_L, k_D=args.k_D)
    with tempfile.TemporaryDirectory() as tmp:
        build_report(out, moth, kin, res, trims=trims, figure_dir=Path(tmp))
    print(f"wrote {out}")
    return EXIT_OK


def build_report(
    out: Path,
    moth: Any,
    kin: Any,
    res: Any,
    *,
    trims: dict | None = None,
    figure_dir: Path,
    wingstrokes: Sequence[Any] = (),
    notes: Sequence[str] = (),
) -> dict[str, Path]:
    """Figures into ``figure_dir`` and one HTML page at ``out``; returns the figures."""
    from mothbem.geometry.measures import MORPHOMETRIC_UNITS, morphometrics
    from mothbem.model.evaluation import evaluate
    from mothbem.output import figures, report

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
    morph = morphometrics(moth)
    mrows = [
        {"quantity": k, "value": v, "unit": MORPHOMETRIC_UNITS.get(k, "")}
        for k, v in morph.items()
        if not isinstance(v, dict)
    ]
    sections = [
        ("Morphometrics", report.table(mrows)),
        (
            "Kinematics",
            report.table(
                report.kinematics_rows(kin),
                caption=f"{kin.name or ''}: n = {kin.n:.3f} Hz, "
                f"beta_r = {math.degrees(kin.beta_r):.3f} deg",
            ),
        ),
    ]
    eval_rows = [
        {"quantity": "Fx / mg", "value": res.residuals[0]},
        {"quantity": "Fz / mg", "value": res.residuals[1] - 1.0},
        {"quantity": "My / (mg r2)", "value": res.residuals[2]},
    ]
    eval_rows += [{"quantity": f"P {k} (W/kg)", "value": v} for k, v in res.power.per_kg.items()]
    sections.append(
        (f"Evaluation (k_L = {res.k_L:.3f}, k_D = {res.k_D:.3f})", report.table(eval_rows))
    )
    trim_figs = {}
    if trims:
        from mothbem.equilibrium.search import trim_table

        sections.append(("Trim search", report.table(_table_rows(trim_table(trims)))))
        for label, t in trims.items():
            tres = evaluate(moth, t.best.kinematics, k_L=t.best.k_L, k_D=t.best.k_D)
            name = "trimmed_forces_" + "".join(ch if ch.isalnum() else "_" for ch in label) + ".png"
            paths[name] = figure_dir / name
            figures.plot_forces(
                tres,
                path=paths[name],
                title=f"trimmed at {label}" + ("" if t.trimmed else " (NOT trimmed)"),
            )
            trim_figs[name] = f"Force components of the trimmed kinematics, {label}"
            pr = [{"quantity": f"P {k} (W/kg)", "value": v} for k, v in tres.power.per_kg.items()]
            sections.append((f"Power, trimmed at {label}", report.table(pr)))
    captions = {
        "wing.png": "The combined wing, its strips, pitching axis and quarter chord",
        "kinematics.png": "Kinematics over one wingstroke (bold: mean)",
        "forces.png": "Aerodynamic force components, normalised by weight",
        "aero_inertial.png": "Aerodynamic (solid) and inertial (dashed) force",
        **trim_figs,
    }
    sections.append(
        ("Figures", "".join(report.figure_html(p, captions.get(n, n)) for n, p in paths.items()))
    )
    report.write_report(
        out, title=f"mothbem report: {moth.name or 'moth'}", sections=sections, notes=notes
    )
    return paths


def cmd_demo(args: argparse.Namespace) -> int:
    from mothbem.cli.demo import run_demo

    return run_demo(Path(args.out_dir), quick=args.quick, seed=args.seed)


def _add_output(p: argparse.ArgumentParser, csv: bool = True) -> None:
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    if csv:
        p.add_argument("--out", metavar="FILE.csv", help="also write the table to a CSV file")


def _add_kinematics(p: argparse.ArgumentParser, trimmed: bool = True) -> None:
    p.add_argument("--kinematics", metavar="FILE.toml", help="a kinematics file")
    p.add_argument(
        "--species",
        metavar="CODE",
        help="a bundled species' Table S6 kinematics (see `mothbem species`)",
    )
    if trimmed:
        p.add_argument(
            "--trimmed",
            action="store_true",
            help="with --species: the trimmed Table S4 kinematics instead",
        )


def _add_model(p: argparse.ArgumentParser) -> None:
    p.add_argument("--k-L", dest="k_L", type=float, default=1.0, help="lift factor (default 1)")
    p.add_argument("--k-D", dest="k_D", type=float, default=1.0, help="drag factor (default 1)")
    p.add_argument("--speed", type=float, help="set the mean forward speed, m/s")


def build_parser() -> argparse.ArgumentParser:
    from mothbem import __version__
    from mothbem.model.evaluation import DEFAULT_N_SAMPLES

    parser = argparse.ArgumentParser(
        prog="mothbem", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"mothbem {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("species", help="list the bundled species and tables")
    _add_output(p)
    p.set_defaults(func=cmd_species)

    p = sub.add_parser("evaluate", help="forces, moments and power of a moth over a wingstroke")
    p.add_argument("moth", metavar="MOTH.toml")
    _add_kinematics(p)
    _add_model(p)
    p.add_argument("--n-samples", type=int, default=DEFAULT_N_SAMPLES)
    _add_output(p)
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("kinematics", help="landmark CSVs to per-wingstroke and mean kinematics")
    p.add_argument(
        "csv",
        nargs="+",
        metavar="TRACKS.csv",
        help="XMALab/DLTdv 3-D point exports, one per individual",
    )
    p.add_argument(
        "--columns",
        required=True,
        help="role=name,... (plumb=top;bottom) or a JSON/TOML file mapping roles",
    )
    p.add_argument("--fps", type=float, required=True, help="frame rate, Hz")
    p.add_argument("--unit", default="mm", help="length unit of the files (default mm)")
    p.add_argument(
        "--wind",
        default="0,0,0",
        help="air velocity in the file frame, m/s: x,y,z (write a negative first "
        "component as --wind=-0.7,0,0)",
    )
    p.add_argument("--gravity", help="gravity direction x,y,z (instead of a plumb line)")
    p.add_argument("--smoothing", type=int, default=10, help="moving-average window, frames")
    p.add_argument("--name", help="name of the species average")
    p.add_argument("--out-dir", required=True, help="folder for kinematics.toml and tables")
    _add_output(p, csv=False)
    p.set_defaults(func=cmd_kinematics)

    p = sub.add_parser("trim", help="search for equilibrium kinematics (one moth or many)")
    p.add_argument("moth", nargs="+", metavar="MOTH.toml")
    p.add_argument(
        "--kinematics",
        nargs="+",
        metavar="FILE.toml",
        help="one kinematics file per moth (may hold [bounds])",
    )
    p.add_argument("--species", metavar="CODE", help="a bundled species' Table S6 kinematics")
    p.add_argument("--bounds", metavar="FILE.toml", help="a file whose [bounds] to use")
    p.add_argument(
        "--condition",
        action="append",
        metavar="recorded|SPEED",
        help="flight condition; repeat for several (default: recorded)",
    )
    p.add_argument("--n-zeros", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--method", default="least_squares", help="least_squares (default), nelder-mead or closest"
    )
    p.add_argument("--save-kinematics", metavar="DIR", help="write the trimmed kinematics here")
    _add_output(p)
    p.set_defaults(func=cmd_trim)

    p = sub.add_parser("configure", help="swap parts between two moths (SI Figs. S9-S10)")
    p.add_argument("base_moth", metavar="BASE_MOTH.toml")
    p.add_argument("base_kinematics", metavar="BASE_KIN.toml")
    p.add_argument("donor_moth", metavar="DONOR_MOTH.toml")
    p.add_argument("donor_kinematics", metavar="DONOR_KIN.toml")
    p.add_argument(
        "--swap",
        action="append",
        metavar="PART[+PART]",
        help="parts from the donor: wing_shape, wing_size, wing, body, kinematics, "
        "frequency, stroke_plane, speed; repeat for several configurations",
    )
    p.add_argument("--plot", metavar="FIG.png", help="draw the configurations' forces")
    p.add_argument("--n-samples", type=int, default=DEFAULT_N_SAMPLES)
    _add_output(p)
    p.set_defaults(func=cmd_configure)

    p = sub.add_parser("plot", help="draw a figure (PNG or SVG by the suffix)")
    p.add_argument("what", choices=["wing", "kinematics", "forces", "inertial"])
    p.add_argument("moth", nargs="?", metavar="MOTH.toml")
    p.add_argument("-o", "--output", required=True, metavar="FIG.png")
    _add_kinematics(p)
    _add_model(p)
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("report", help="one self-contained HTML page: tables and figures")
    p.add_argument("moth", metavar="MOTH.toml")
    _add_kinematics(p)
    p.add_argument("--k-L", dest="k_L", type=float, default=1.0)
    p.add_argument("--k-D", dest="k_D", type=float, default=1.0)
    p.add_argument("--trim", action="store_true", help="also trim and report the result")
    p.add_argument("--condition", action="append", metavar="recorded|SPEED")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("-o", "--output", required=True, metavar="REPORT.html")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("demo", help="the whole analysis on the bundled example hawkmoth")
    p.add_argument("--out-dir", default="mothbem-demo", help="folder for the outputs")
    p.add_argument("--quick", action="store_true", help="fewer trim zeros (faster)")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mothbem`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "what", None) in ("wing", "forces", "inertial") and not args.moth:
        parser.error(f"plot {args.what} needs a MOTH.toml")
    try:
        if getattr(args, "out", None):
            _check_writable(Path(args.out))  # before any work
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            return int(args.func(args))
    except (CliError, ValueError, OSError) as exc:
        print(f"mothbem {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print(f"mothbem {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = [
    "EXIT_OK",
    "EXIT_NEGATIVE",
    "EXIT_INPUT",
    "EXIT_INTERRUPTED",
    "CliError",
    "cmd_species",
    "cmd_evaluate",
    "cmd_trim",
    "cmd_configure",
    "cmd_kinematics",
    "cmd_plot",
    "cmd_report",
    "build_report",
    "cmd_demo",
    "build_parser",
    "main",
]
