"""``mothbem trim``: the trim search for equilibrium kinematics, one moth or many."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from mothbem._util.files import check_folder_target, staged_dir
from mothbem.cli.common import (
    EXIT_NEGATIVE,
    EXIT_OK,
    CliError,
    add_output,
    conditions,
    emit,
    kinematics_arg,
    moth_arg,
    table_rows,
)


def register(sub: Any) -> None:
    """Add the ``trim`` subcommand."""
    p = sub.add_parser(
        "trim",
        help="search for equilibrium kinematics (one moth or many)",
        description="Multi-start bounded search for kinematics and trim factors k_L, k_D "
        "whose wingstroke-mean force and pitching moment balance the weight (every "
        "|eps_i| <= 0.01). Exit code 1 when a moth does not trim.",
    )
    p.add_argument("moth", nargs="+", metavar="MOTH.toml", help="moth files")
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
    p.add_argument("--n-zeros", type=int, default=10, help="zeros to find (default 10)")
    p.add_argument("--seed", type=int, default=0, help="seed of the start points (default 0)")
    p.add_argument(
        "--method", default="least_squares", help="least_squares (default), nelder-mead or closest"
    )
    p.add_argument("--save-kinematics", metavar="DIR", help="write the trimmed kinematics here")
    add_output(p)
    p.set_defaults(func=run)


def bounds_arg(path: str | None, from_kin: dict[str, Any] | None) -> dict[str, Any] | None:
    """The ``[bounds]`` of ``--bounds FILE``, else those of the kinematics file."""
    if path is None:
        return from_kin
    from mothbem.io.kinematics_file import read_kinematics

    _, b = read_kinematics(path)
    if b is None:
        raise CliError(f"{path}: has no [bounds] table")
    return b


def _cases(args: argparse.Namespace) -> list[tuple[str, Any, Any, Any]]:
    """(label, moth, kinematics, bounds) per moth file."""
    from mothbem.io.kinematics_file import read_kinematics

    if args.kinematics and len(args.kinematics) != len(args.moth):
        raise CliError(
            f"{len(args.moth)} moth file(s) but {len(args.kinematics)} "
            "--kinematics file(s): give one per moth"
        )
    if args.species and len(args.moth) != 1:
        raise CliError("--species goes with one moth file")
    cases = []
    for i, mpath in enumerate(args.moth):
        moth = moth_arg(mpath)
        if args.kinematics:
            kin, b = read_kinematics(args.kinematics[i])
        else:
            ns = argparse.Namespace(kinematics=None, species=args.species, trimmed=False)
            kin, b = kinematics_arg(ns)
        cases.append((moth.name or Path(mpath).stem, moth, kin, bounds_arg(args.bounds, b)))
    return cases


def _payload(r: Any) -> dict[str, Any]:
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


def _save_kinematics(target: Path, results: dict[str, Any]) -> None:
    from mothbem.io.kinematics_file import write_kinematics

    with staged_dir(target) as stage:
        for k, r in results.items():
            safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in k)
            write_kinematics(
                r.best.kinematics,
                stage / f"{safe}.toml",
                meta={"k_L": r.best.k_L, "k_D": r.best.k_D, "trimmed": bool(r.trimmed)},
            )


def run(args: argparse.Namespace) -> int:
    """Trim every moth at every condition; exit 1 unless all trimmed."""
    from mothbem import equilibrium

    if args.save_kinematics:
        check_folder_target(Path(args.save_kinematics))  # before the search and --out
    results = {}
    for label, moth, kin, bounds in _cases(args):
        for cond in conditions(args):
            key = f"{label} ({cond if cond == 'recorded' else f'{cond:g} m/s'})"
            results[key] = equilibrium.trim(
                moth,
                kin,
                bounds=bounds,
                condition=cond,
                n_zeros=args.n_zeros,
                seed=args.seed,
                method=args.method,
                progress=not args.json and sys.stderr.isatty(),
            )
            if results[key].interrupted:  # Ctrl-C inside the search: stop every condition
                raise KeyboardInterrupt
    rows = table_rows(equilibrium.trim_table(results))
    payload = {k: _payload(r) for k, r in results.items()}
    emit(args, payload, rows, "\n".join(repr(r) for r in results.values()))
    if args.save_kinematics:
        _save_kinematics(Path(args.save_kinematics), results)
    return EXIT_OK if all(r.trimmed for r in results.values()) else EXIT_NEGATIVE


__all__ = ["bounds_arg", "register", "run"]
