"""Reference data bundled with the package: the paper's Tables S4-S6, the species list, and the
illustrative example moth with its files."""

from __future__ import annotations

from mothbem.reference.examples import (
    EXAMPLE_FILES,
    MANDUCA,
    example_files,
    example_kinematics,
    example_moth,
    example_wing,
    write_example_files,
)
from mothbem.reference.tables import (
    COEFF_ORDER,
    species,
    table_s4,
    table_s4_kinematics,
    table_s5,
    table_s6,
    table_s6_kinematics,
)

__all__ = [
    "COEFF_ORDER",
    "species",
    "table_s6",
    "table_s4",
    "table_s5",
    "table_s6_kinematics",
    "table_s4_kinematics",
    "MANDUCA",
    "example_wing",
    "example_kinematics",
    "example_moth",
    "EXAMPLE_FILES",
    "write_example_files",
    "example_files",
]
