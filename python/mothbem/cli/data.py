"""``mothbem species``: the bundled species and tables."""

from __future__ import annotations

import argparse
from typing import Any

from mothbem.cli.common import EXIT_OK, add_output, emit
from mothbem.provenance import Provenance


def register(sub: Any) -> None:
    """Add the ``species`` subcommand."""
    p = sub.add_parser(
        "species",
        help="list the bundled species and tables",
        description="The ten species of Aiello, Sikandar et al. (2021) with their Table S4 "
        "frequency, trim factors and pitching moment, and their Table S5 inertial power.",
    )
    add_output(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """List the bundled species (text, ``--json`` or ``--out``)."""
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
    prov = Provenance.of(
        source="Aiello, Sikandar et al. (2021), J. R. Soc. Interface 18: 20210632, Tables S4-S5"
    )
    emit(args, rows, rows, text, provenance=prov)
    return EXIT_OK


__all__ = ["register", "run"]
