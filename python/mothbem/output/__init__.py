"""Figures (matplotlib) and the HTML report."""

from __future__ import annotations

from mothbem.output.figures import (
    plot_aero_inertial,
    plot_configurations,
    plot_forces,
    plot_kinematics,
    plot_kinematics_comparison,
    plot_moment_power,
    plot_segmentation,
    plot_wing,
)
from mothbem.output.report import figure_html, kinematics_rows, table, write_report

__all__ = [
    "plot_wing",
    "plot_kinematics",
    "plot_kinematics_comparison",
    "plot_segmentation",
    "plot_forces",
    "plot_moment_power",
    "plot_aero_inertial",
    "plot_configurations",
    "table",
    "kinematics_rows",
    "figure_html",
    "write_report",
]
