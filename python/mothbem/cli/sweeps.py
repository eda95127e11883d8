"""``mothbem sweep`` (many cases evaluated, trimmed or analysed for their stability, locally or
on a Dask cluster) and
``mothbem sensitivity`` (Sobol indices over parameter ranges)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from mothbem._util.files import check_writable, jsonable, write_rows_csv
from mothbem._util.optional import optional_import
from mothbem.cli.common import (
    EXIT_INTERRUPTED,
    EXIT_NEGATIVE,
    EXIT_OK,
    RECORD_FLAGS,
    CliError,
    add_aerodynamics,
    input_files,
    moth_arg,
    record_model,
)
from mothbem.provenance import Provenance


def register(sub: Any) -> None:
    """Add the ``sweep`` and ``sensitivity`` subcommands."""
    p = sub.add_parser(
        "sweep",
        help="evaluate, trim or analyse the stability of a grid (or a table) of cases, locally "
        "or on a Dask cluster",
        description="Vary trim unknowns (n, beta_r, chi_mean ... theta_pp, k_L, k_D), "
        "speed (m/s), wing_scale, mass, swap or aerodynamic coefficients (C_L.sin_cos, "
        "C_D.sin3, C_R, ...) "
        "over a full grid (--vary, repeatable) or a table of cases (--cases), evaluate, trim or "
        "analyse the stability of each case (its modes: eigenvalues, kinds, periods, times to "
        "half or double), and write one row a case. Exit 1 when a case failed or a trim found no "
        "zero (the counts on stderr). With --checkpoint, a sweep run again recomputes only the "
        "chunks it lacks. Ctrl-C keeps the chunks done (in the checkpoint) and writes no --out.",
    )
    p.add_argument("moth", metavar="MOTH.toml", help="a moth file")
    p.add_argument("kinematics", metavar="KIN.toml", help="a kinematics file")
    p.add_argument(
        "--vary",
        action="append",
        metavar="NAME=SPEC",
        help="NAME=v1,v2,... or NAME=lo:hi:count (linear); swap=part+part,part,...",
    )
    p.add_argument(
        "--cases",
        metavar="CASES.csv|.parquet",
        help="one case a row (columns: names); a sweep's --out table gives its cases back",
    )
    p.add_argument(
        "--task",
        choices=("evaluate", "trim", "stability"),
        default="evaluate",
        help="evaluate each case (default), trim it, or analyse its stability (mb.stability)",
    )
    p.add_argument(
        "--trim-first",
        action="store_true",
        help="with --task stability: trim each case first (mb.trim with the body drag and "
        "inertial force, the file's bounds) and analyse the trim's best point",
    )
    p.add_argument(
        "--trim-fixed",
        action="append",
        metavar="NAME",
        help="with --trim-first (repeatable): hold this trim unknown at the case's value, e.g. "
        "the one --vary varies (else the trim moves it), besides chi_pp and beta_pp",
    )
    p.add_argument("--donor", nargs=2, metavar=("MOTH.toml", "KIN.toml"), help="for swap")
    p.add_argument("--checkpoint", metavar="DIR", help="keep each finished chunk here")
    p.add_argument("--chunk-size", type=int, help="cases a chunk")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:8786)")
    p.add_argument("--n-samples", type=int, help="samples per wingstroke")
    p.add_argument("--out", metavar="FILE.parquet|.csv", help="write the table")
    add_aerodynamics(p)
    p.set_defaults(func=run_sweep)

    p = sub.add_parser(
        "sensitivity",
        help="Sobol indices of forces, residuals and power to parameter ranges",
        description="First-order and total Sobol indices (SALib) with bootstrap confidence "
        "intervals and a convergence check (indices at N/2 and N within their CIs, every CI "
        "no wider than --ci-tolerance), on the batch path.",
    )
    p.add_argument("moth", metavar="MOTH.toml", help="a moth file")
    p.add_argument("kinematics", metavar="KIN.toml", help="a kinematics file")
    p.add_argument(
        "--range",
        action="append",
        required=True,
        metavar="NAME=LO:HI",
        help="repeatable: a sweep parameter (n, phi_pp, ..., k_L, speed, wing_scale, mass) or an "
        "aerodynamic coefficient (C_L.sin_cos, C_D.sin3, C_R, ..., rotational_drag)",
    )
    p.add_argument("--output", action="append", metavar="NAME", help="an output (default all)")
    p.add_argument(
        "--n-base",
        "--n",
        dest="n",
        type=int,
        default=1024,
        help="base sample size, a power of 2 (1024; --n is its old spelling)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed (0)")
    p.add_argument(
        "--ci-tolerance",
        type=float,
        default=0.1,
        help="largest CI half-width of a converged index (0.1)",
    )
    p.add_argument("--plot", metavar="FIG.png", help="draw the indices with their CIs")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--out", metavar="FILE.csv", help="write the table")
    add_aerodynamics(p)
    p.set_defaults(func=run_sensitivity)


def parse_values(spec: str) -> tuple[str, Any]:
    """``NAME=v1,v2`` or ``NAME=lo:hi:count`` as (name, values).

    Raises
    ------
    CliError
        Not of either form.
    """
    name, sep, rest = spec.partition("=")
    if not sep or not name or not rest:
        raise CliError(f"--vary must be NAME=v1,v2,... or NAME=lo:hi:count, got {spec!r}")
    if name == "swap":
        return name, [tuple(p for p in v.split("+") if p) for v in rest.split(",")]
    try:
        if ":" in rest:
            lo, hi, count = rest.split(":")
            return name, np.linspace(float(lo), float(hi), int(count))
        return name, [float(v) for v in rest.split(",")]
    except ValueError:
        raise CliError(f"--vary {spec!r}: values must be numbers (lo:hi:count)") from None


def read_cases(path: str) -> Any:
    """The cases of ``--cases FILE``: a CSV or Parquet table, one case a row. A table a sweep
    wrote (``--out``) gives its cases back: its output columns are left out, so the same sweep
    runs again on the same cases.

    Raises
    ------
    CliError
        The file's suffix is neither ``.csv`` nor ``.parquet``.
    FileFormatError
        The file cannot be read as that table.
    """
    from mothbem.exceptions import FileFormatError
    from mothbem.sweeps.chunks import TASKS, output_columns

    pd = optional_import("pandas", "--cases")
    suffix = Path(path).suffix
    if suffix not in (".csv", ".parquet"):
        raise CliError(f"--cases must end in .csv or .parquet, got {path!r}")
    try:
        if suffix == ".parquet":
            frame = pd.read_parquet(path)
        else:
            frame = pd.read_csv(path, comment="#", keep_default_na=False, na_values=[""])
    except (OSError, ValueError, ImportError) as exc:
        raise FileFormatError(f"{path}: cannot read the cases ({exc})") from None
    outputs = {c for task in TASKS for c in output_columns(task)}
    return frame[[c for c in frame.columns if c not in outputs]]


def _vary(args: argparse.Namespace) -> Any:
    if (args.vary is None) == (args.cases is None):
        raise CliError("give the cases as --vary NAME=... (repeatable) or --cases FILE.csv")
    if args.cases is not None:
        return read_cases(args.cases)
    out: dict[str, Any] = {}
    for spec in args.vary:
        name, values = parse_values(spec)
        if name in out:
            raise CliError(f"--vary {name} given twice")
        out[name] = values
    return out


def _write(frame: Any, out: str, prov: Provenance) -> None:
    from mothbem.sweeps.checkpoint import atomic_write_parquet

    path = Path(out)
    if path.suffix == ".parquet":
        atomic_write_parquet(frame, path, prov)
    elif path.suffix == ".csv":
        write_rows_csv(path, frame.to_dict("records"), header=prov.csv_header())
    else:
        raise CliError(f"--out must end in .parquet or .csv, got {out!r}")


def _report(frame: Any, record: dict[str, Any]) -> int:
    """Print the cases by status; exit 1 (the counts on stderr) unless every case is ok."""
    counts = record["settings"]["cases_by_status"]
    print(f"{len(frame)} case(s): " + ", ".join(f"{v} {k}" for k, v in counts.items() if v))
    if record["status"] == "complete":
        return EXIT_OK
    bad = ", ".join(f"{counts[k]} {k}" for k in ("failed", "not trimmed") if counts[k])
    print(
        f"mothbem sweep: {len(frame) - counts['ok']} of {len(frame)} case(s) not ok ({bad}; "
        "see their status and message)",
        file=sys.stderr,
    )
    return EXIT_NEGATIVE


def run_sweep(args: argparse.Namespace) -> int:
    """Run a sweep; exit 1 when a case failed or a trim found no zero, 130 when interrupted.

    Raises
    ------
    CliError
        A bad ``--vary`` or ``--cases`` spec, or options that do not go together.
    InputError
        A bad input file, output path, option value or ``--scheduler`` address.
    """
    from mothbem.equilibrium.bounds import DEFAULT_FIXED
    from mothbem.equilibrium.search import trim_keywords
    from mothbem.io.kinematics_file import read_kinematics
    from mothbem.sweeps.run import SweepInterrupted, sweep

    if args.out is not None and Path(args.out).suffix not in (".parquet", ".csv"):
        raise CliError(f"--out must end in .parquet or .csv, got {args.out!r}")
    if args.trim_first and args.task != "stability":
        raise CliError(f"--trim-first goes with --task stability, not --task {args.task}")
    if args.trim_fixed and not args.trim_first:
        raise CliError("--trim-fixed goes with --trim-first")
    if args.scheduler is not None:
        from mothbem.sweeps.distributed import check_address

        check_address(args.scheduler, "--scheduler")
    moth = moth_arg(args.moth)
    record = read_kinematics(args.kinematics)
    kin, bounds = record.kinematics, record.bounds
    opts: dict[str, Any] = {}
    if args.donor:
        opts["donor"] = (moth_arg(args.donor[0]), read_kinematics(args.donor[1]).kinematics)
    if args.task == "trim" and bounds:
        opts["bounds"] = bounds
    if args.trim_first:
        first: dict[str, Any] = {"bounds": bounds} if bounds else {}
        if args.trim_fixed:  # besides those the trim holds by default
            first["fixed"] = sorted(DEFAULT_FIXED | set(args.trim_fixed))
        opts["trim"] = first
    # the flags, else the file's [model] (the set a swept coefficient is set on; for trims
    # k_L, k_D are the start values)
    model = record_model(args, record)
    names = trim_keywords() if args.task == "trim" else {k: k for k in RECORD_FLAGS}
    opts.update({names[k]: model[k] for k in RECORD_FLAGS if model[k] is not None})
    vary = _vary(args)
    try:
        frame = sweep(
            moth,
            kin,
            vary,
            task=args.task,
            client=args.scheduler,
            checkpoint=args.checkpoint,
            chunk_size=args.chunk_size,
            **opts,
        )
    except SweepInterrupted as exc:
        unwritten = f"; {args.out} not written" if args.out else ""
        print(f"mothbem sweep: {exc}{unwritten}", file=sys.stderr)
        return EXIT_INTERRUPTED
    files = input_files(args, "moth", "kinematics", "cases", "aerodynamics")
    files += list(args.donor or [])
    record = frame.attrs["provenance"]
    prov = Provenance.of(files, status=record["status"], **record["settings"])
    if args.out is not None:
        _write(frame, args.out, prov)
        print(f"wrote {args.out}")
    else:
        print(frame.to_string(max_rows=20))
    return _report(frame, record)


def _ranges(specs: list[str]) -> dict[str, tuple[float, float]]:
    out = {}
    for spec in specs:
        name, sep, rest = spec.partition("=")
        try:
            lo, hi = (float(v) for v in rest.split(":"))
        except ValueError:
            raise CliError(f"--range must be NAME=LO:HI, got {spec!r}") from None
        if not sep or not name:
            raise CliError(f"--range must be NAME=LO:HI, got {spec!r}")
        out[name] = (lo, hi)
    return out


def run_sensitivity(args: argparse.Namespace) -> int:
    """Sobol indices."""
    from mothbem.io.kinematics_file import read_kinematics
    from mothbem.sensitivities.variance import sobol

    if args.plot:
        check_writable(Path(args.plot))
    moth = moth_arg(args.moth)
    record = read_kinematics(args.kinematics)
    model = record_model(args, record)  # the flags, else the file's [model]
    given = {k: model[k] for k in RECORD_FLAGS if k != "aerodynamics" and model[k] is not None}
    res = sobol(
        moth,
        record.kinematics,
        _ranges(args.range),
        outputs=args.output,
        n_base=args.n,
        seed=args.seed,
        ci_tolerance=args.ci_tolerance,
        aerodynamics=model["aerodynamics"],
        **given,
    )
    rows = res.table()
    prov = Provenance.of(
        input_files(args, "moth", "kinematics", "aerodynamics"),
        ranges=res.ranges,
        n_base=res.n_base,
        seed=res.seed,
        ci_tolerance=res.ci_tolerance,
    )
    if args.out:
        write_rows_csv(Path(args.out), rows, header=prov.csv_header())
    if args.plot:
        res.plot(args.plot)
    if args.json:
        payload = {
            "rows": rows,
            "converged": res.converged,
            "suggested_n_base": res.suggested_n_base,
            "provenance": prov.as_dict(),
        }
        print(json.dumps(jsonable(payload), indent=2))
    else:
        print(res.to_pandas().to_string(index=False, float_format=lambda v: f"{v:.4f}"))
        print(
            "converged (every index moved <= its CI between N/2 and N, every CI half-width "
            f"<= {res.ci_tolerance:g}): {res.converged}"
        )
        if not res.converged:  # the base sample size that would be needed: the flag's words
            print(res.hint().replace("a base sample size of ", "--n ", 1))
    return EXIT_OK


__all__ = ["parse_values", "read_cases", "register", "run_sensitivity", "run_sweep"]
