"""Plausibility checks: values that are valid but outside what flying insects do.

Each check warns (:class:`~mothbem.exceptions.PlausibilityWarning`) with the value, its unit
and the usual range, and says what usually causes it. The ranges are deliberately wide: they
catch unit mix-ups (millimetres read as metres, a wrong frame rate), not unusual insects.
"""

from __future__ import annotations

import warnings

from mothbem.exceptions import PlausibilityWarning

__all__ = ["RANGES", "check_plausible"]

#: Usual ranges (low, high, unit, likely cause when outside) of the quantities checked.
RANGES: dict[str, tuple[float, float, str, str]] = {
    "wing length": (1e-3, 0.2, "m", "a length unit mix-up (mm read as m?)"),
    "body length": (1e-3, 0.2, "m", "a length unit mix-up (mm read as m?)"),
    "flight speed": (0.0, 10.0, "m/s", "a length unit or frame-rate mix-up, or the wind's sign"),
    "wingbeat frequency": (1.0, 1000.0, "Hz", "a wrong frame rate"),
    "frames per wingbeat": (
        10.0,
        float("inf"),
        "frames",
        "too low a frame rate to fit 3 harmonics",
    ),
}


def check_plausible(quantity: str, value: float, where: str = "", stacklevel: int = 3) -> bool:
    """Warn when ``value`` of ``quantity`` (a key of :data:`RANGES`) is outside its usual
    range; returns whether it was inside."""
    lo, hi, unit, cause = RANGES[quantity]
    if lo <= value <= hi:
        return True
    span = f"{lo:g} to {hi:g} {unit}" if hi != float("inf") else f"at least {lo:g} {unit}"
    prefix = f"{where}: " if where else ""
    warnings.warn(
        f"{prefix}{quantity} {value:.4g} {unit} is outside the usual range ({span}); "
        f"check for {cause}",
        PlausibilityWarning,
        stacklevel=stacklevel,
    )
    return False
