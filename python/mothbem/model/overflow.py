"""Name the input behind a kernel overflow: when the model's mean force or moment is not finite,
the kernel says so without saying why; this module finds the largest kinematics coefficient (or
sampled state) and the largest strip length, so that the error names them."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from mothbem.exceptions import ModelOverflowError
from mothbem.kinematics.series import ANGLES, VARIABLES

#: The columns of a Fourier coefficient table (``Kinematics.as_array()``), per series.
COEFFICIENTS: tuple[str, ...] = ("a0", "a1", "a2", "a3", "b1", "b2", "b3")

_DERIVATIVES = ("", "'", "''")


def _unit(variable: str, derivative: int = 0) -> str:
    base = "rad" if variable in ANGLES else "m/s"
    return base + ("" if derivative == 0 else f"/s^{derivative}" if derivative > 1 else "/s")


def largest_coefficient(table: Any, n: float) -> str:
    """``"kinematics coefficient u.a0 = 1e+160 m/s"``: the largest in magnitude of a (7, 7)
    coefficient table (or ``n`` when that is larger)."""
    t = np.abs(np.asarray(table, dtype=float))
    i, j = (int(x) for x in np.unravel_index(int(np.argmax(t)), t.shape))
    v = VARIABLES[i]
    value = float(np.asarray(table, dtype=float)[i, j])
    if abs(n) > abs(value):
        return f"the wingbeat frequency n = {n!r} Hz"
    return f"kinematics coefficient {v}.{COEFFICIENTS[j]} = {value!r} {_unit(v)}"


def largest_state(states: Any) -> str:
    """``"sampled state phi'' = 1e+200 rad/s^2 (sample 3)"``: the largest of (7, 3, N) states."""
    s = np.asarray(states, dtype=float)
    i, d, k = (int(x) for x in np.unravel_index(int(np.argmax(np.abs(s))), s.shape))
    v = VARIABLES[i]
    return f"sampled state {v}{_DERIVATIVES[d]} = {float(s[i, d, k])!r} {_unit(v, d)} (sample {k})"


def largest_length(moth: Any) -> str:
    """``"strip length c[12] = 1e+40 m"``: the largest strip value of the moth's wing."""
    w = moth.wing
    best = max(
        ((name, int(np.argmax(np.abs(a))), a) for name, a in (("r", w.r), ("c", w.c), ("e", w.e))),
        key=lambda x: abs(float(x[2][x[1]])),
    )
    name, k, arr = best
    return f"strip {name}[{k}] = {float(arr[k])!r} m"


@contextmanager
def named_overflow(describe: Callable[[int | None], str], moth: Any) -> Iterator[None]:
    """Turn the kernel's :class:`~mothbem.exceptions.ModelOverflowError` (which names the
    series) into one that also names ``describe(item)`` (the largest kinematics input of that
    batch item, or of the one evaluation for None) and the moth's largest strip length.

    Raises
    ------
    ModelOverflowError
        The model overflowed (the message names the series, the batch item and the inputs, and
        says they are the largest).
    """
    try:
        yield
    except ModelOverflowError as exc:
        raise overflow_error(exc, describe, moth) from None


def overflow_error(
    exc: ModelOverflowError, describe: Callable[[int | None], str], moth: Any
) -> ModelOverflowError:
    """The kernel's overflow ``exc`` named as :func:`named_overflow` names it (for a caller that
    catches it itself: a ``try`` costs nothing until it raises)."""
    text = str(exc)
    m = re.search(r"batch item (\d+)", text)
    item = int(m.group(1)) if m else None
    where = f"kinematics[{item}]: " if item is not None else ""
    return ModelOverflowError(
        f"{where}the model overflowed ({text}): its largest kinematics input is "
        f"{describe(item)}, its largest {largest_length(moth)}; check their magnitudes and "
        "units (SI: m, s, rad)"
    )


__all__ = [
    "COEFFICIENTS",
    "largest_coefficient",
    "largest_length",
    "largest_state",
    "named_overflow",
    "overflow_error",
]
