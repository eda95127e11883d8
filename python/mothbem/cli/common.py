"""What every subcommand shares: exit codes, the user-error type, output (JSON, CSV, text),
and the arguments several subcommands take (moth, kinematics, model factors, conditions)."""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mothbem._util.files import jsonable, write_rows_csv
from mothbem.exceptions import CliError as CliError
from mothbem.provenance import Provenance

#: Exit codes: success; the job ran but its answer is negative (a trim that found no
#: equilibrium); bad input or usage; interrupted.
EXIT_OK, EXIT_NEGATIVE, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def emit(
    args: argparse.Namespace,
    payload: Any,
    rows: Sequence[dict[str, Any]] | None,
    text: str,
    provenance: Provenance | None = None,
) -> None:
    """Print JSON (``--json``), write rows to ``--out`` CSV, or print the text summary.

    With ``provenance``, the CSV starts with its ``#`` lines and a JSON object payload gets a
    ``provenance`` member.
    """
    out = getattr(args, "out", None)
    if out is not None and rows is not None:
        header = provenance.csv_header() if provenance is not None else ""
        write_rows_csv(Path(out), rows, header=header)
    if getattr(args, "json", False):
        if provenance is not None and isinstance(payload, dict):
            payload = {**payload, "provenance": provenance.as_dict()}
        print(json.dumps(jsonable(payload), indent=2))
    else:
        print(text)
        if out is not None and rows is not None:
            print(f"wrote {out}")


def input_files(args: argparse.Namespace, *names: str) -> list[str]:
    """The files among ``args``' attributes ``names`` (each a path, a list of paths or None)."""
    out: list[str] = []
    for name in names:
        value = getattr(args, name, None)
        if value is None:
            continue
        out += [str(v) for v in value] if isinstance(value, list) else [str(value)]
    return out


def moth_arg(path: str) -> Any:
    """The moth of a MOTH.toml argument."""
    from mothbem.io.moth_file import read_moth

    return read_moth(path)


def kinematics_arg(args: argparse.Namespace) -> Any:
    """The :class:`~mothbem.model.record.KinematicsRecord` of ``--kinematics FILE``, or
    of ``--species CODE`` [``--trimmed``] (a bundled species: no bounds, no trim settings).

    Raises
    ------
    CliError
        Neither or both of ``--kinematics`` and ``--species`` are given.
    FileFormatError
        The kinematics file cannot be read.
    """
    from mothbem.io.kinematics_file import read_kinematics
    from mothbem.model.record import KinematicsRecord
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
    return KinematicsRecord(kin)


#: The flag that overrides each field of a kinematics file's ``[model]`` (None: no flag).
RECORD_FLAGS: dict[str, str | None] = {
    "k_L": "k_L",
    "k_D": "k_D",
    "aerodynamics": "aerodynamics",
    "n_samples": "n_samples",
    "options": None,
    "constants": None,
}


def record_model(args: argparse.Namespace, record: Any) -> dict[str, Any]:
    """The model arguments of a command: each flag the user gave (``--k-L``, ``--k-D``,
    ``--aerodynamics``, ``--n-samples``), else what the kinematics file's ``[model]`` carries
    (also its options and constants), else None (the library's default). Prints one line
    saying what it applied from the file (on stderr with ``--json``).

    Returns
    -------
    dict
        ``k_L``, ``k_D``, ``aerodynamics``, ``options``, ``constants``, ``n_samples``; with
        ``applied`` (the names taken from the file).

    Raises
    ------
    CliError
        An ``--aerodynamics`` file that is not a coefficient set.
    FileFormatError
        The ``--aerodynamics`` file cannot be read.
    """
    import sys

    given: dict[str, Any] = {}
    for key, flag in RECORD_FLAGS.items():
        value = getattr(args, flag, None) if flag is not None else None
        if key == "aerodynamics":
            value = aerodynamics_arg(args)
        given[key] = value
    carried = record.model
    applied = [k for k in carried if given.get(k) is None]
    out = {k: (carried[k] if k in applied else v) for k, v in given.items()}
    if applied:
        where = record.path or "the kinematics"
        line = f"applied from {where}: {record.describe(applied)}"
        overridden = [f"--{RECORD_FLAGS[k]}".replace("_", "-") for k in carried if k not in applied]
        if overridden:
            line += f" (overridden by {', '.join(overridden)})"
        print(line, file=sys.stderr if getattr(args, "json", False) else sys.stdout)
    out["applied"] = applied
    return out


def apply_speed(kin: Any, speed: float | None) -> Any:
    """``kin`` (kinematics or a record of them) with its mean forward speed set to ``speed``
    (m/s), or as it is."""
    if speed is None:
        return kin
    if hasattr(kin, "kinematics") and hasattr(kin, "bounds"):  # a KinematicsRecord
        import dataclasses

        return dataclasses.replace(kin, kinematics=kin.kinematics.with_forward_speed(speed))
    return kin.with_forward_speed(speed)


def conditions(args: argparse.Namespace) -> list[Any]:
    """The flight conditions of repeated ``--condition``: "recorded" or speeds in m/s.

    Raises
    ------
    CliError
        A condition is neither 'recorded' nor a speed in m/s.
    """
    out: list[Any] = []
    for c in args.condition or ["recorded"]:
        if c == "recorded":
            out.append("recorded")
        else:
            try:
                out.append(float(c))
            except ValueError:
                raise CliError(
                    f"--condition must be 'recorded' or a speed in m/s, got {c!r}"
                ) from None
    return out


def table_rows(table: Any) -> list[dict[str, Any]]:
    """Rows of a trim table as dicts (one per moth and condition)."""
    if hasattr(table, "rows"):
        rows = table.rows() if callable(table.rows) else table.rows
        return [dict(r) for r in rows]
    return [dict(r) for r in table]


def add_output(p: argparse.ArgumentParser, csv: bool = True) -> None:
    """``--json`` and (``csv``) ``--out FILE.csv``."""
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    if csv:
        p.add_argument("--out", metavar="FILE.csv", help="also write the table to a CSV file")


def add_kinematics(p: argparse.ArgumentParser, trimmed: bool = True) -> None:
    """``--kinematics FILE`` or ``--species CODE`` (and ``--trimmed``)."""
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


def add_model(p: argparse.ArgumentParser, speed: bool = True) -> None:
    """``--k-L``, ``--k-D`` and (``speed``) ``--speed``."""
    p.add_argument(
        "--k-L",
        dest="k_L",
        type=float,
        help="lift factor (default: the kinematics file's [model] k_L, else 1)",
    )
    p.add_argument(
        "--k-D",
        dest="k_D",
        type=float,
        help="drag factor (default: the kinematics file's [model] k_D, else 1)",
    )
    if speed:
        p.add_argument("--speed", type=float, help="set the mean forward speed, m/s")


def add_aerodynamics(p: argparse.ArgumentParser) -> None:
    """``--aerodynamics FILE.toml``: a calibration (``mothbem calibrate --out``) or an
    aerodynamics file whose coefficients to use instead of the default model's."""
    p.add_argument(
        "--aerodynamics",
        metavar="FILE.toml",
        help="coefficients from a calibration (mothbem calibrate --out) or aerodynamics file",
    )


def aerodynamics_arg(args: argparse.Namespace) -> Any:
    """The :class:`mothbem.Aerodynamics` of ``--aerodynamics FILE``, or None when not given.

    Raises
    ------
    CliError
        If the file is not TOML.
    FileFormatError
        If the file cannot be read.
    """
    import tomllib

    from mothbem._util.files import read_text
    from mothbem.model import Aerodynamics

    path = getattr(args, "aerodynamics", None)
    if path is None:
        return None
    try:
        doc = tomllib.loads(read_text(path, "calibration or aerodynamics TOML"))
    except tomllib.TOMLDecodeError as exc:
        raise CliError(f"{path}: not TOML: {exc}") from None
    if "calibration" in doc:
        from mothbem.calibration.result import Calibration

        return Calibration.from_toml(path).aerodynamics
    return Aerodynamics.from_toml(path)


__all__ = [
    "EXIT_INPUT",
    "EXIT_INTERRUPTED",
    "EXIT_NEGATIVE",
    "EXIT_OK",
    "CliError",
    "add_aerodynamics",
    "aerodynamics_arg",
    "add_kinematics",
    "add_model",
    "add_output",
    "apply_speed",
    "conditions",
    "emit",
    "input_files",
    "kinematics_arg",
    "moth_arg",
    "RECORD_FLAGS",
    "record_model",
    "table_rows",
]
