"""Third-order Fourier series of the kinematic parameters (SI eq. [1], docs/model.md section 2).

A series is held as seven coefficients ``[a0, a1, a2, a3, b1, b2, b3]``:

``x(t) = a0 + sum_{k=1..3} a_k cos(2 pi k n t) + b_k sin(2 pi k n t)``

with ``n`` the wingbeat frequency (Hz). Derivatives are analytic. Fitting is a linear
least-squares problem because ``n`` is known.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from mothbem.exceptions import InputError

Array = NDArray[np.float64]


ORDER = 3


N_COEFFS = 2 * ORDER + 1


COEFF_NAMES = ("a0", "a1", "a2", "a3", "b1", "b2", "b3")


def series(coeffs: ArrayLike, n: float, t: ArrayLike, derivative: int = 0) -> Array:
    """Evaluate a Fourier series (or its ``derivative``-th time derivative) at times ``t`` (s).

    ``coeffs`` has shape (7,) or (..., 7); the result has shape ``coeffs.shape[:-1] + t.shape``.
    """
    a = np.asarray(coeffs, dtype=float)
    t = np.asarray(t, dtype=float)
    k = np.arange(1, ORDER + 1)
    w = 2.0 * np.pi * n * k  # (3,)
    ph = np.multiply.outer(t, w)  # t.shape + (3,)
    cos, sin = np.cos(ph), np.sin(ph)
    # d^m/dt^m of cos = w^m cos(. + m pi/2); of sin likewise.
    if derivative == 0:
        dc, ds = cos, sin
    else:
        wm = w**derivative
        shift = derivative * np.pi / 2.0
        dc = wm * np.cos(ph + shift)
        ds = wm * np.sin(ph + shift)
    ak, bk = a[..., 1 : ORDER + 1], a[..., ORDER + 1 :]
    out = np.einsum("...k,tk->...t", ak, dc.reshape(-1, ORDER)) + np.einsum(
        "...k,tk->...t", bk, ds.reshape(-1, ORDER)
    )
    if derivative == 0:
        out = out + a[..., :1]
    return out.reshape(a.shape[:-1] + t.shape)


def design_matrix(t: ArrayLike, n: float) -> Array:
    """The (len(t), 7) matrix whose product with ``[a0..a3, b1..b3]`` is the series at ``t``."""
    t = np.asarray(t, dtype=float)
    k = np.arange(1, ORDER + 1)
    ph = np.multiply.outer(t, 2.0 * np.pi * n * k)
    return np.column_stack([np.ones_like(t), np.cos(ph), np.sin(ph)])


def fit_series(t: ArrayLike, x: ArrayLike, n: float) -> tuple[Array, float]:
    """Least-squares third-order fit of samples ``x(t)`` at known frequency ``n``.

    Returns the coefficients and the RMS residual (same unit as ``x``).
    """
    A = design_matrix(t, n)
    x = np.asarray(x, dtype=float)
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    resid = x - A @ coef
    return coef, float(np.sqrt(np.mean(resid**2)))


def extrema(coeffs: ArrayLike, n: float = 1.0, *, samples: int = 720) -> tuple[float, float]:
    """Minimum and maximum of a series over one period, refined to ~1e-12 by Brent's method."""
    a = np.asarray(coeffs, dtype=float)
    period = 1.0 / n
    t = np.arange(samples) * period / samples
    x = series(a, n, t)
    dt = period / samples
    i_lo, i_hi = int(np.argmin(x)), int(np.argmax(x))

    def refine(sign: float, i: int) -> float:
        res = minimize_scalar(
            lambda s: sign * float(series(a, n, np.array([s]))[0]),
            bounds=(t[i] - dt, t[i] + dt),
            method="bounded",
            options={"xatol": 1e-12 * period},
        )
        return sign * min(float(res.fun), sign * float(x[i]))

    out = (refine(1.0, i_lo), refine(-1.0, i_hi))
    return float(out[0]), float(out[1])


def peak_to_peak(coeffs: ArrayLike, n: float = 1.0) -> float:
    """Peak-to-peak value ``max - min`` of a series over one period."""
    lo, hi = extrema(coeffs, n)
    return hi - lo


def set_mean_pp(
    coeffs: ArrayLike, mean: ArrayLike, pp: ArrayLike, *, pp0: ArrayLike | None = None
) -> Array:
    """Coefficients of ``x'(t) = mean + (pp / pp0) (x(t) - a0)`` (docs/model.md section 2).

    The waveform's shape and phase are kept: ``a0' = mean`` and every harmonic is scaled by
    ``pp / pp0``. Vectorised: many series (rows, batches) are set at once.

    Parameters
    ----------
    coeffs : array_like, shape (..., 7)
        Series coefficients ``[a0, a1, a2, a3, b1, b2, b3]``.
    mean, pp : array_like
        The new mean (a0) and peak-to-peak.
    pp0 : array_like, optional
        The peak-to-peak of ``coeffs`` if already known; default computed by
        :func:`peak_to_peak`, series by series.

    Returns
    -------
    ndarray, shape (..., 7)
        The new coefficients (a new array), with the leading shape of ``coeffs``, ``mean``,
        ``pp`` and ``pp0`` broadcast together (e.g. one (5, 7) table of series and (B, 5) means
        and p-p give (B, 5, 7)).

    Raises
    ------
    InputError
        ``pp`` is not 0 for a series whose ``pp0`` is 0 (a constant series has no waveform to
        scale).
    """
    a = np.asarray(coeffs, dtype=float)
    if pp0 is None:
        rows = a.reshape(-1, a.shape[-1])
        pp0 = np.array([peak_to_peak(r) for r in rows]).reshape(a.shape[:-1])
    pp0_a = np.asarray(pp0, dtype=float)
    pp_a = np.asarray(pp, dtype=float)
    lead = np.broadcast_shapes(a.shape[:-1], np.shape(mean), pp_a.shape, pp0_a.shape)
    pp0_b, pp_b = np.broadcast_to(pp0_a, lead), np.broadcast_to(pp_a, lead)
    flat = pp0_b == 0.0
    if np.any(flat & (pp_b != 0.0)):
        raise InputError("pp: cannot set a peak-to-peak on a constant series (pp0 = 0)")
    scale = np.divide(pp_b, pp0_b, out=np.zeros(lead), where=~flat)
    out = a * scale[..., None]
    out[..., 0] = mean
    return out


def phase_shift(coeffs: ArrayLike, s: ArrayLike) -> Array:
    """Coefficients of ``x(t + s T)``, the series advanced by ``s`` periods.

    Parameters
    ----------
    coeffs : array_like, shape (..., 7)
        Series coefficients ``[a0, a1, a2, a3, b1, b2, b3]``.
    s : array_like
        Shift in periods, broadcast to ``coeffs``' leading shape.

    Returns
    -------
    ndarray, shape (..., 7)
        ``a_k' = a_k cos(2 pi k s) + b_k sin(2 pi k s)``, ``b_k' = b_k cos - a_k sin``.
    """
    c = np.asarray(coeffs, dtype=float)
    ang = 2.0 * np.pi * np.multiply.outer(np.asarray(s, dtype=float), np.arange(1, ORDER + 1))
    ca, sa = np.cos(ang), np.sin(ang)
    out = c.copy()
    a, b = c[..., 1 : 1 + ORDER], c[..., 1 + ORDER :]
    out[..., 1 : 1 + ORDER] = a * ca + b * sa
    out[..., 1 + ORDER :] = b * ca - a * sa
    return out


__all__ = [
    "ORDER",
    "N_COEFFS",
    "COEFF_NAMES",
    "series",
    "design_matrix",
    "fit_series",
    "extrema",
    "peak_to_peak",
    "set_mean_pp",
    "phase_shift",
]
