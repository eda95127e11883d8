"""Centred moving averages of landmark tracks, and their gain (the extraction smooths the tracks
before it differentiates them)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem._util.validate import positive_int

Array = NDArray[np.float64]


# -- smoothing ------------------------------------------------------------------------------------
def moving_average_weights(window: int) -> Array:
    """Weights of the centred moving average of ``window`` frames.

    Odd ``window``: ``window`` equal weights. Even ``window``: ``window + 1`` taps, the two end
    taps at half weight (the centred "2 x W" moving average), so that the filter has no delay.
    ``window = 1`` is no smoothing.
    """
    window = positive_int("smoothing window", window)
    if window % 2:
        return np.full(window, 1.0 / window)
    w = np.full(window + 1, 1.0 / window)
    w[0] = w[-1] = 0.5 / window
    return w


def moving_average(x: ArrayLike, window: int, axis: int = 0) -> Array:
    """Centred moving average of ``window`` frames along ``axis``.

    The first and last ``window // 2`` entries, where the window does not fit, are NaN.
    """
    a = np.asarray(x, dtype=float)
    w = moving_average_weights(window)
    h = (w.size - 1) // 2
    if h == 0:
        return a.copy()
    a = np.moveaxis(a, axis, 0)
    n = a.shape[0]
    out = np.full_like(a, np.nan)
    if n > 2 * h:
        cs = np.cumsum(np.concatenate([np.zeros((1,) + a.shape[1:]), a]), axis=0)
        if window % 2:
            out[h : n - h] = (cs[2 * h + 1 :] - cs[: n - 2 * h]) / window
        else:
            inner = cs[2 * h : n] - cs[1 : n - 2 * h + 1]  # taps -h+1 .. h-1
            out[h : n - h] = (inner + 0.5 * (a[: n - 2 * h] + a[2 * h :])) / window
    return np.moveaxis(out, 0, axis)


def moving_average_gain(frequency: ArrayLike, window: int, fps: float) -> Array:
    """Gain of :func:`moving_average` at ``frequency`` (Hz) for frames at ``fps`` (Hz).

    For example, ``window=10`` at 2000 fps: 0.975, 0.90, 0.79 at 25, 50, 75 Hz; at 67 Hz
    (a 30-frame wingstroke) the third harmonic (201 Hz) is all but removed (gain ~ 0).
    """
    w = moving_average_weights(window)
    h = (w.size - 1) // 2
    k = np.arange(-h, h + 1)
    om = 2.0 * np.pi * np.asarray(frequency, dtype=float) / fps
    return np.tensordot(np.cos(np.multiply.outer(om, k)), w, axes=([-1], [0]))


__all__ = ["moving_average_weights", "moving_average", "moving_average_gain"]
