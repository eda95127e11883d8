"""Shared by the model tests: a kernel model built by hand, bypassing the Python checks."""

from __future__ import annotations

from typing import Any

from mothbem import _core

__all__ = ["kernel_model"]


def kernel_model(strips: Any, **overrides: Any) -> Any:
    """A ``_core.Model`` of ``strips`` with a 1 g body, the default constants and model switches;
    ``overrides`` replace any of its keyword arguments (a constant included)."""
    kw: dict[str, Any] = {
        "mass": 1e-3,
        "wing_mass": 0.0,
        "length": 0.04,
        "hinge_x": 0.0,
        "hinge_z": 0.0,
        **_core.DEFAULT_CONSTANTS,
        "added_mass": "potential_flow",
        "pitch_rate": "planar",
        "spanwise_flow": "kept",
    }
    return _core.Model(strips, **{**kw, **overrides})
