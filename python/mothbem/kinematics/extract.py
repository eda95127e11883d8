"""Kinematics from 3-D landmark tracks (SI sections D, G, H; docs/model.md sections 1-2).

One job: :class:`~mothbem.tracks.tracks.LandmarkTracks` in, per-wingstroke and mean
:class:`~mothbem.kinematics.series.Kinematics` out. The steps, in order:

1. **Smoothing.** A centred moving average of ``smoothing`` frames (the SI's 10;
   :func:`mothbem.tracks.smoothing.moving_average`) is applied to the tracks. The smoothed tracks are
   used to *find* the wingstrokes and to judge each waveform's periodicity and fit quality. The
   Fourier coefficients are fitted to the **unsmoothed** (interpolated) tracks by default
   (``fit_smoothed=False``): a moving average attenuates the harmonics the fit keeps (10 frames
   at 2000 fps: gain 0.97, 0.90, 0.79 for the 1st-3rd harmonic of a 25 Hz wingbeat, and ~0 for
   the 3rd harmonic of a 67 Hz one) while it rejects no noise *within* the fitted band, which
   is all the third-order least-squares fit retains anyway. ``fit_smoothed=True`` fits the
   smoothed tracks as the SI did, attenuation included.
2. **Body frames** (docs/model.md 1). Per frame, ``x_l`` = unit(head - thorax), gravity ``g`` from
   the plumb line, ``chi = atan2(-x_l . g, |x_l - (x_l . g) g|)`` (nose up > 0);
   ``z_l`` = unit(g - (g . x_l) x_l), i.e. the sagittal plane is vertical (the SI's "vertical
   sagittal plane"; body roll is not part of the model), ``y_l = z_l x x_l``. The body-attached
   frame ``b`` (``x_b`` the horizontal projection of ``x_l``, ``z_b = g``, ``y_b = z_b x x_b``)
   is treated as the SI does, as inertial: it "undergoes only translational motion" (SI F.1),
   so ``x_b`` is held at the mean heading of each wingstroke. (A per-frame heading would turn
   the digitising jitter of the short head-thorax axis, ~0.02 rad per frame for 0.2 mm of
   noise on a 13 mm axis, into sweep noise.) ``l`` is then ``b`` pitched by chi,
   ``v_b = Ry(chi) v_l``.
3. **Body-fixed landmarks** (head, both hinges) are replaced by their mean position in ``l``
   (removing digitising jitter). For the head this is a no-op for the angles (``x_l`` is defined
   by it); it fixes the body length used for reporting. The wing is measured from the held
   right hinge.
4. **Body velocity relative to the air**: ``v = d(thorax)/dt - wind``, with ``wind`` the air's
   velocity in the file's frame; ``u = v . x_b``, ``w = v . z_b`` (down > 0); the side-slip
   ``v . y_b`` is reported in the quality figures, not fitted. The Fourier series of u and w
   are fitted to the COM's air-relative *displacement* (``thorax - wind t``) with the
   integrated basis, so no numerical derivative enters the coefficients; the per-frame series
   (:attr:`KinematicsSet.series`) and fit-quality figures use a five-point derivative.
5. **Wingstrokes**: a preliminary stroke plane over the whole recording gives a preliminary
   sweep phi (smoothed); each wingstroke starts at a maximum of phi (the onset of the
   downstroke), located to a fraction of a frame by a local quartic fit; ``n = 1 / period``
   between consecutive onsets.
6. **Stroke plane per wingstroke**: the least-squares plane through the hinge and the wing-tip
   path, with the SI's assumption that it is fixed to the body during the wingstroke, in the
   form the model represents: ``R_s^b(t) = Rx(beta_r) Ry(-beta(t))`` with constant ``beta_r``
   and ``beta(t) = beta_body - chi(t)`` (the plane pitches with the body about its own ``y_s``
   axis). ``beta_body`` and ``beta_r`` minimise the weighted sum of squared distances of the tip
   from the moving plane (Gauss-Newton from the ordinary least-squares plane in ``l``). (A rigid
   attachment to ``l`` would pitch the plane about ``y_b`` instead; the two differ by
   O(beta_r x chi_pp), which a constant-``beta_r`` model cannot represent.) ``x_s`` points
   forward (``|beta| < 90 deg``) and ``y_s`` outward.
7. **Wing angles**: the tip direction in ``s`` is ``(-sin phi cos theta, cos phi cos theta,
   sin theta)`` (docs/model.md 1); the trailing-edge point in the wing frame ``w``
   (``v_s = Rz(phi) Rx(theta) v_w``) lies at ``-c b`` from the span axis, ``b = (cos alpha, 0,
   -sin alpha)``, so ``alpha = atan2(q_z, -q_x)``.
8. **Fourier fit** per wingstroke and parameter at the known ``n`` (linear least squares,
   :func:`mothbem.conventions.fourier.design_matrix`), samples weighted by the part of their frame interval
   inside the wingstroke, so a period that is not a whole number of frames is covered exactly
   once. The time origin ``t0`` is then moved to the maximum of the fitted phi series (a
   sub-frame refinement of the onset; the coefficients are phase-rotated accordingly).
9. **Periodicity test** (:class:`PeriodicityTest`): the end-minus-start mismatch of each
   waveform, and the fit residual of the smoothed waveform; wingstrokes that fail are kept
   aside in ``excluded`` with the reasons.
10. **Averaging**: :attr:`KinematicsSet.mean` averages the coefficients (i.e. the waveforms in
    normalised time) and ``n``, ``beta_r`` over the kept wingstrokes;
    :func:`average_kinematics` pools individuals of a species. ``bounds`` are the min/max over
    kept wingstrokes of the trim unknowns.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem._util.files import atomic_write_text
from mothbem._util.text import frames_text
from mothbem._util.validate import finite_scalar, positive_int
from mothbem.conventions import fourier, frames
from mothbem.exceptions import InputError
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.tracks.smoothing import moving_average, moving_average_gain, moving_average_weights
from mothbem.tracks.tracks import LandmarkTracks

Array = NDArray[np.float64]


UNITS: dict[str, str] = {
    "chi": "rad",
    "beta": "rad",
    "phi": "rad",
    "theta": "rad",
    "alpha": "rad",
    "u": "m/s",
    "w": "m/s",
}


#: Trim unknowns whose per-wingstroke min/max :attr:`KinematicsSet.bounds` reports.
BOUND_NAMES: tuple[str, ...] = (
    "n",
    "beta_r",
    "chi_mean",
    "chi_pp",
    "beta_mean",
    "beta_pp",
    "phi_mean",
    "phi_pp",
    "alpha_mean",
    "alpha_pp",
    "theta_mean",
    "theta_pp",
)


#: Default amplitude floors of the periodicity test (rad for angles, m/s for speeds).
DEFAULT_FLOORS: dict[str, float] = {
    "chi": 0.1,
    "beta": 0.1,
    "phi": 0.1,
    "theta": 0.1,
    "alpha": 0.1,
    "u": 0.5,
    "w": 0.5,
}


_IX = {v: i for i, v in enumerate(VARIABLES)}


# =================================================================================================
# Geometry (vectorised over frames)
# =================================================================================================
def _unit(v: Array) -> tuple[Array, Array]:
    n = np.linalg.norm(v, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / n[..., None], n


@dataclass(frozen=True, eq=False)
class BodyFrames:
    """Body-long and body-attached frames per frame (docs/model.md 1).

    Attributes
    ----------
    l, b : (N, 3, 3) ndarray
        Rotation matrices whose columns are the frame's x, y, z axes in the file's frame, so
        ``v_file = l @ v_l`` and ``v_file = b @ v_b``.
    chi : (N,) ndarray
        Body angle, rad (nose up > 0).
    """

    l: Array
    b: Array
    chi: Array


def body_frames(head: ArrayLike, thorax: ArrayLike, gravity: ArrayLike) -> BodyFrames:
    """Body-long frame ``l``, body-attached frame ``b`` and body angle chi per frame.

    Parameters
    ----------
    head, thorax : (N, 3) or (3,) array_like
        Head tip and thorax-abdomen junction (the COM), any length unit, file frame.
    gravity : (3,) array_like
        Direction of gravity (down) in the file frame.

    Returns
    -------
    BodyFrames

    Raises
    ------
    ValueError
        If the head coincides with the thorax or the body axis is vertical in some frame
        (message lists the frame indices).
    """
    h = np.atleast_2d(np.asarray(head, float))
    c = np.atleast_2d(np.asarray(thorax, float))
    g, gn = _unit(np.asarray(gravity, float))
    if not gn > 0:
        raise InputError("gravity must be a non-zero vector")
    xl, ln = _unit(h - c)
    bad = ~(ln > 1e-9 * max(1.0, float(np.nanmax(ln)) if ln.size else 1.0))
    if bad.any():
        raise InputError(
            f"head coincides with thorax in frame(s) {np.flatnonzero(bad)[:8].tolist()}"
        )
    up = xl @ g  # = -sin(chi)
    horiz = xl - up[:, None] * g
    xb, hn = _unit(horiz)
    vertical = ~(hn > 1e-6)
    if vertical.any():
        raise InputError(
            f"the body axis is vertical in frame(s) "
            f"{np.flatnonzero(vertical)[:8].tolist()}; x_b is undefined"
        )
    zb = np.broadcast_to(g, xb.shape)
    yb = np.cross(zb, xb)
    zl, _ = _unit(g - up[:, None] * xl)
    yl = np.cross(zl, xl)
    chi = np.arctan2(-up, np.einsum("ni,ni->n", xl, xb))
    return BodyFrames(l=np.stack([xl, yl, zl], axis=-1), b=np.stack([xb, yb, zb], axis=-1), chi=chi)


@dataclass(frozen=True)
class StrokePlane:
    """Stroke plane of one wingstroke, fixed to the body (docs/model.md 1, SI G).

    ``beta(t) = beta_body - chi(t)`` and ``R_s^b(t) = Rx(beta_r) Ry(-beta(t))``.

    Attributes
    ----------
    beta_body : float
        Stroke-plane angle relative to the body long axis, ``beta + chi``, rad.
    beta_r : float
        Stroke-plane roll, rad.
    rms : float
        Weighted RMS distance of the tip path from the plane, in the unit of the input.
    """

    beta_body: float
    beta_r: float
    rms: float = 0.0

    def beta(self, chi: ArrayLike) -> Array:
        """Stroke-plane angle ``beta = beta_body - chi``, rad."""
        return self.beta_body - np.asarray(chi, float)

    def normal(self, chi: ArrayLike) -> Array:
        """``z_s`` in ``b`` at body angles ``chi``: ``(-sin b, -sin br cos b, cos br cos b)``."""
        return frames.r_sb(self.beta_r, self.beta(chi))[..., :, 2]


def _fit_planes(d: Array, chi: Array, w: Array, iterations: int = 30) -> tuple[Array, Array, Array]:
    """Batched :func:`fit_stroke_plane`: d (K, L, 3), chi and w (K, L) -> beta_body, beta_r,
    rms (K,). Zero weights mark padding."""
    wsum = w.sum(axis=-1)
    # start: ordinary least-squares plane through the origin in the pitch-corrected frame l
    e = frames.rotate_back(frames.r_lb(chi), d)  # d in l
    m = np.einsum("kl,kli,klj->kij", w, e, e)
    nl = np.linalg.eigh(m)[1][..., 0]  # (K, 3)
    cm = (w * chi).sum(axis=-1) / wsum
    nb = frames.rotate(frames.r_lb(cm), nl)  # n_l in b at the mean chi
    nb = np.where(nb[:, 2:3] < 0, -nb, nb)
    bb = -np.arcsin(np.clip(nb[:, 0], -1.0, 1.0)) + cm
    br = np.arctan2(-nb[:, 1], nb[:, 2])

    def along(rot: Array, k: int) -> Array:
        return np.einsum("kli,kli->kl", rot[..., :, k], d)  # (column k of rot) . d

    for _ in range(iterations):
        # s in b: R = Rx(beta_r) Ry(-beta), columns x_s, y_s, z_s; the residual z_s . d, and its
        # derivatives -x_s . d (beta_body) and -cos(beta) y_s . d (beta_r; y_s = Rx(beta_r) y).
        rot = frames.r_sb(br[:, None], bb[:, None] - chi)
        r = along(rot, 2)
        j0 = -along(rot, 0)
        j1 = -rot[..., 0, 0] * along(rot, 1)
        h00, h01, h11 = (w * j0 * j0).sum(-1), (w * j0 * j1).sum(-1), (w * j1 * j1).sum(-1)
        g0, g1 = (w * j0 * r).sum(-1), (w * j1 * r).sum(-1)
        det = h00 * h11 - h01 * h01
        with np.errstate(invalid="ignore", divide="ignore"):
            s0 = np.where(det > 0, -(h11 * g0 - h01 * g1) / det, 0.0)
            s1 = np.where(det > 0, -(h00 * g1 - h01 * g0) / det, 0.0)
        bb, br = bb + s0, br + s1
        if max(np.max(np.abs(s0)), np.max(np.abs(s1))) < 1e-14:
            break
    r = along(frames.r_sb(br[:, None], bb[:, None] - chi), 2)
    return bb, br, np.sqrt((w * r * r).sum(-1) / wsum)


def fit_stroke_plane(d: ArrayLike, chi: ArrayLike, weights: ArrayLike | None = None) -> StrokePlane:
    """Least-squares stroke plane through the hinge, fixed to the body (see :class:`StrokePlane`).

    Parameters
    ----------
    d : (N, 3) array_like
        Wing tip relative to the hinge, in ``b`` (any length unit).
    chi : (N,) array_like or float
        Body angle at each sample, rad.
    weights : (N,) array_like, optional
        Sample weights (default 1).

    Returns
    -------
    StrokePlane
        ``beta_body, beta_r`` minimising ``sum w (z_s(t) . d)^2`` with
        ``z_s(t) = Rx(beta_r) Ry(-(beta_body - chi(t))) z`` (Gauss-Newton from the ordinary
        least-squares plane in the body-long frame), ``x_s`` forward (``|beta| < 90 deg`` at the
        mean chi) and ``y_s`` outward (``|beta_r| < 90 deg``).
    """
    d = np.asarray(d, float)
    if d.ndim != 2 or d.shape[1] != 3 or d.shape[0] < 3:
        raise InputError(f"d must be (N, 3) with N >= 3, got shape {d.shape}")
    chi = np.broadcast_to(np.asarray(chi, float), d.shape[:1])
    w = np.ones(d.shape[0]) if weights is None else np.asarray(weights, float)
    bb, br, rms = _fit_planes(d[None], chi[None], w[None])
    return StrokePlane(beta_body=float(bb[0]), beta_r=float(br[0]), rms=float(rms[0]))


def wing_angles(
    d: ArrayLike, te: ArrayLike | None, beta: ArrayLike, beta_r: ArrayLike
) -> tuple[Array, Array, Array | None]:
    """Sweep phi, deviation theta and feathering alpha from tip and trailing-edge points.

    Parameters
    ----------
    d : (..., 3) array_like
        Wing tip relative to the hinge, in ``b``.
    te : (..., 3) array_like or None
        Trailing-edge point relative to the hinge, in ``b``.
    beta : (...) array_like or float
        Stroke-plane angle, rad.
    beta_r : (...) array_like or float
        Stroke-plane roll, rad.

    Returns
    -------
    phi, theta, alpha : (...) ndarray
        rad; ``alpha`` is None without ``te``. The tip direction in ``s`` is
        ``(-sin phi cos theta, cos phi cos theta, sin theta)``; the trailing edge lies at
        ``-c (cos alpha, 0, -sin alpha)`` from the span axis in the wing frame ``w``
        (``v_s = Rz(phi) Rx(theta) v_w``). phi in (-pi, pi], theta in [-pi/2, pi/2], alpha in
        (-pi, pi] (not unwrapped).
    """
    d = np.asarray(d, float)
    be = np.asarray(beta, float)
    brr = np.asarray(beta_r, float)
    r_sb = frames.r_sb(brr, be)
    ds = frames.rotate_back(r_sb, d)  # tip in s
    phi = np.arctan2(-ds[..., 0], ds[..., 1])
    theta = np.arctan2(ds[..., 2], np.hypot(ds[..., 0], ds[..., 1]))
    if te is None:
        return phi, theta, None
    q_s = frames.rotate_back(r_sb, np.asarray(te, float))
    q = frames.rotate_back(frames.r_ws(phi, theta), q_s)  # trailing edge in w
    alpha = np.arctan2(q[..., 2], -q[..., 0])
    return phi, theta, alpha


# =================================================================================================
# Periodicity test, results
# =================================================================================================
@dataclass(frozen=True)
class PeriodicityTest:
    """Which wingstrokes count as periodic (SI E: "Wingstrokes with at least one non-periodic
    parameter waveform were excluded").

    Applied to each of the seven waveforms of a wingstroke, with ``scale = max(pp,
    floors[name])`` (pp of its fitted series). A wingstroke fails if any waveform fails either:

    * **mismatch** -- a periodic waveform ends where it started, ``x(t0 + T) = x(t0)``. Both
      values are estimated by least-squares quadratics through the unsmoothed waveform within
      ``+- window * T`` (at least 3 frames) of each end (for u and w: the slopes of quadratics
      through the COM's air-relative displacement), and the wingstroke fails if
      ``|mismatch| > max_mismatch * scale`` **and** ``|mismatch| > z * se``, ``se`` its standard
      error for the per-frame noise, the larger of the estimates from the wingstroke's
      Fourier-fit residuals and from the quadratics' residuals (so digitising noise alone does
      not exclude it). It catches a moth speeding up or pitching up during the wingstroke, or
      a tracking slip.
    * **residual** -- the third-order series cannot follow the smoothed waveform:
      ``rms > max_rms * scale``.

    The floors keep near-constant waveforms (a hawkmoth's chi or theta) from failing on small
    absolute changes. (A linear trend fitted with the series would be a poor statistic: over
    one period it is nearly a combination of the three harmonics.)

    Parameters
    ----------
    max_mismatch : float
        Largest end-minus-start mismatch, as a fraction of the waveform's scale.
    z : float
        Mismatches smaller than ``z`` standard errors are never counted.
    max_rms : float
        Largest RMS residual of the smoothed waveform, as a fraction of its scale.
    window : float
        Half-width of the end windows, as a fraction of the period (at least 3 frames).
    floors : mapping
        Smallest scale per parameter (rad for angles, m/s for speeds); missing names take
        :data:`DEFAULT_FLOORS`.
    """

    max_mismatch: float = 0.25
    z: float = 4.0
    max_rms: float = 0.25
    window: float = 0.1
    floors: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_FLOORS))

    def __post_init__(self) -> None:
        finite_scalar("max_mismatch", self.max_mismatch, positive=True)
        finite_scalar("z", self.z, nonnegative=True)
        finite_scalar("max_rms", self.max_rms, positive=True)
        w = finite_scalar("window", self.window, positive=True)
        if w > 0.25:
            raise InputError(f"window must be <= 0.25 (of a period), got {w!r}")
        unknown = sorted(set(self.floors) - set(VARIABLES))
        if unknown:
            raise InputError(
                f"floors has unknown parameter(s) {unknown}; expected some of {list(VARIABLES)}"
            )
        for k, v in self.floors.items():
            finite_scalar(f"floors[{k!r}]", v, nonnegative=True)

    def reasons(
        self,
        pp: Mapping[str, float],
        mismatch: Mapping[str, float],
        rms: Mapping[str, float],
        mismatch_se: Mapping[str, float] | None = None,
    ) -> tuple[str, ...]:
        """Why a wingstroke with these figures is not periodic (empty: it is)."""
        out = []
        for v in VARIABLES:
            scale = max(pp[v], self.floors.get(v, DEFAULT_FLOORS[v]))
            unit = UNITS[v]
            se = 0.0 if mismatch_se is None else mismatch_se[v]
            mm = mismatch[v]
            if abs(mm) > self.max_mismatch * scale and abs(mm) > self.z * se:
                nse = f"{abs(mm) / se:.1f}" if se > 0 else "inf"
                out.append(
                    f"{v} ends {mm:+.3g} {unit} from where it started ("
                    f"{abs(mm) / scale:.2f} of its scale {scale:.3g} {unit}, limit "
                    f"{self.max_mismatch:g}; {nse} standard errors)"
                )
            if rms[v] > self.max_rms * scale:
                out.append(
                    f"{v} misfits the 3rd-order series by {rms[v]:.3g} {unit} RMS ("
                    f"{rms[v] / scale:.2f} of its scale {scale:.3g} {unit}, limit "
                    f"{self.max_rms:g})"
                )
        return tuple(out)


@dataclass(frozen=True, eq=False)
class FitQuality:
    """Fit quality of one wingstroke, per parameter.

    Attributes
    ----------
    rms : dict
        RMS residual of the third-order series fitted to the smoothed waveform (rad or m/s).
    r2 : dict
        Coefficient of determination of that fit (NaN for a constant waveform).
    mismatch : dict
        End-minus-start mismatch ``x(t0 + T) - x(t0)`` of the unsmoothed waveform (rad or m/s;
        see :class:`PeriodicityTest`).
    mismatch_se : dict
        Standard error of ``mismatch`` (rad or m/s).
    pp : dict
        Peak-to-peak of the fitted series (rad or m/s).
    n_samples : int
        Frames in the wingstroke.
    interpolated : float
        Fraction of the wing-tip and trailing-edge frames that were interpolated.
    plane_rms : float
        RMS distance of the tip from the stroke plane, m.
    sideslip : float
        Mean side-slip speed ``v`` (along ``y_b``), m/s (not part of the model).
    """

    rms: dict[str, float]
    r2: dict[str, float]
    mismatch: dict[str, float]
    mismatch_se: dict[str, float]
    pp: dict[str, float]
    n_samples: int
    interpolated: float
    plane_rms: float
    sideslip: float

    def __repr__(self) -> str:
        worst_r2 = min((v for v in self.r2.values() if np.isfinite(v)), default=np.nan)
        return (
            f"FitQuality(n_samples={self.n_samples}, min R^2={worst_r2:.3f}, "
            f"phi rms={np.degrees(self.rms['phi']):.2g} deg, "
            f"alpha rms={np.degrees(self.rms['alpha']):.2g} deg, "
            f"plane rms={1e3 * self.plane_rms:.2g} mm, "
            f"interpolated={100 * self.interpolated:.0f} %)"
        )


@dataclass(frozen=True, eq=False)
class Wingstroke:
    """One wingstroke's fitted kinematics.

    Attributes
    ----------
    kinematics : Kinematics
        The fitted series, time origin at ``t0``.
    t0 : float
        Onset of the downstroke (maximum of the fitted phi), s, in the file's time base
        (``frame / fps``).
    n : float
        Wingbeat frequency, Hz.
    beta_r : float
        Stroke-plane roll, rad.
    beta_body : float
        Stroke-plane angle relative to the body axis (``beta + chi``), rad.
    quality : FitQuality
    kept : bool
        Whether it passed the periodicity test.
    reasons : tuple of str
        Why it was excluded (empty if kept).
    index : int
        Position in its recording (0-based).
    source : str
        The recording (file) it came from.
    frames : (int, int)
        First and last frame numbers it covers.
    """

    kinematics: Kinematics
    t0: float
    n: float
    beta_r: float
    beta_body: float
    quality: FitQuality
    kept: bool
    reasons: tuple[str, ...]
    index: int
    source: str
    frames: tuple[int, int]

    @property
    def coeffs(self) -> dict[str, Array]:
        """Fitted coefficients, name -> ``[a0, a1, a2, a3, b1, b2, b3]``."""
        return self.kinematics.coeffs

    def as_array(self) -> Array:
        """The (7, 7) coefficient table (rows in :data:`~mothbem.kinematics.series.VARIABLES` order)."""
        return self.kinematics.as_array()

    def __repr__(self) -> str:
        status = "kept" if self.kept else f"excluded: {self.reasons[0] if self.reasons else ''}"
        return (
            f"Wingstroke({self.source!r} #{self.index}, t0={self.t0:.5f} s, "
            f"frames {self.frames[0]}-{self.frames[1]}, n={self.n:.4g} Hz, "
            f"beta_r={np.degrees(self.beta_r):.3g} deg, "
            f"phi_pp={np.degrees(self.quality.pp['phi']):.4g} deg, {status})"
        )


class Table(list):
    """A tidy table: a list of dict rows with the same keys, and :meth:`to_csv`."""

    def __init__(
        self, rows: Iterable[Mapping[str, Any]] = (), columns: Sequence[str] | None = None
    ) -> None:
        super().__init__(dict(r) for r in rows)
        self.columns: tuple[str, ...] = (
            tuple(columns) if columns is not None else (tuple(self[0]) if self else ())
        )

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the table as CSV, atomically (a temporary file renamed into place)."""
        path = Path(path)
        buf = io.StringIO()
        wr = csv.DictWriter(buf, fieldnames=list(self.columns), lineterminator="\n")
        wr.writeheader()
        for row in self:
            wr.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
        return atomic_write_text(path, buf.getvalue(), parents=True)

    def __repr__(self) -> str:
        cols = ", ".join(self.columns[:8]) + (", ..." if len(self.columns) > 8 else "")
        return f"Table({len(self)} rows x {len(self.columns)} columns: {cols})"


TABLE_COLUMNS: tuple[str, ...] = (
    "source",
    "wingstroke",
    "t0_s",
    "n_Hz",
    "beta_r_rad",
    "beta_body_rad",
    "kept",
    "reason",
    "variable",
    "unit",
    *fourier.COEFF_NAMES,
    "mean",
    "pp",
    "rms",
    "r2",
    "mismatch",
    "mismatch_se",
    "n_samples",
    "interpolated",
)


class KinematicsSet:
    """Wingstrokes of one recording, or pooled over the individuals of a species.

    Attributes
    ----------
    name : str
        A label (the file name, or the species).
    wingstrokes : list of Wingstroke
        The kept wingstrokes (passed the periodicity test).
    excluded : list of Wingstroke
        The excluded ones; each has ``.reasons``.
    all : list of Wingstroke
        Both, in recording and time order.
    mean : Kinematics
        The average over the kept wingstrokes (see ``weight``).
    bounds : dict
        Name -> ``(lo, hi)``: min/max over the kept wingstrokes of :data:`BOUND_NAMES`
        (Hz, rad).
    table : Table
        One row per wingstroke and parameter: coefficients, n, beta_r and quality figures.
    series : dict or None
        Per-frame smoothed waveforms of a single recording (``t`` s, ``chi, beta, phi, theta,
        alpha`` rad, ``u, v, w`` m/s, ``wingstroke`` index or -1); the wing angles are those of
        each frame's wingstroke plane, NaN outside wingstrokes.
    weight : {"wingstroke", "individual"}
        How :attr:`mean` weighs: every wingstroke equally (the SI), or every individual (a
        recording of :func:`extract_kinematics`, or an input set of
        :func:`average_kinematics`) equally.
    """

    def __init__(
        self,
        wingstrokes: Sequence[Wingstroke],
        *,
        name: str,
        series: Mapping[str, Array] | None = None,
        weight: str = "wingstroke",
        sources: Sequence[str] | None = None,
        settings: Mapping[str, Any] | None = None,
        groups: Sequence[Sequence[Wingstroke]] | None = None,
    ) -> None:
        if weight not in ("wingstroke", "individual"):
            raise InputError(f"weight must be 'wingstroke' or 'individual', got {weight!r}")
        self.name = name
        self.all: list[Wingstroke] = list(wingstrokes)
        self.wingstrokes: list[Wingstroke] = [w for w in self.all if w.kept]
        self.excluded: list[Wingstroke] = [w for w in self.all if not w.kept]
        self.series = dict(series) if series is not None else None
        self.weight = weight
        self.sources: tuple[str, ...] = (
            tuple(sources)
            if sources is not None
            else tuple(dict.fromkeys(w.source for w in self.all))
        )
        self.settings = dict(settings or {})
        self._groups = (
            [list(g) for g in groups]
            if groups is not None
            else [[w for w in self.all if w.source == src] for src in self.sources]
        )
        self._mean: Kinematics | None = None
        self._bounds: dict[str, tuple[float, float]] | None = None

    def _need_kept(self, what: str) -> None:
        if not self.wingstrokes:
            why = "; ".join(f"#{w.index} ({w.source}): {w.reasons[0]}" for w in self.excluded[:3])
            raise InputError(
                f"{self.name}: no wingstroke passed the periodicity test, so there "
                f"is no {what} ({len(self.excluded)} excluded"
                f"{': ' + why if why else ''})"
            )

    @property
    def mean(self) -> Kinematics:
        """Average of the kept wingstrokes' series, n and beta_r (a Kinematics)."""
        if self._mean is None:
            self._need_kept("mean")
            if self.weight == "wingstroke":
                groups = [self.wingstrokes]
            else:
                groups = [[w for w in g if w.kept] for g in self._groups]
                groups = [g for g in groups if g]
            tabs = [np.mean([w.as_array() for w in g], axis=0) for g in groups]
            ns = [np.mean([w.n for w in g]) for g in groups]
            brs = [np.mean([w.beta_r for w in g]) for g in groups]
            self._mean = Kinematics.from_array(
                float(np.mean(ns)),
                float(np.mean(brs)),
                np.mean(tabs, axis=0),
                name=f"{self.name} mean",
            )
        return self._mean

    @property
    def bounds(self) -> dict[str, tuple[float, float]]:
        """Min/max over the kept wingstrokes of n, beta_r, and the means and p-p of chi, beta,
        phi, alpha, theta (Hz, rad): the trim search's bounds."""
        if self._bounds is None:
            self._need_kept("bounds")
            vals: dict[str, list[float]] = {k: [] for k in BOUND_NAMES}
            for w in self.wingstrokes:
                vals["n"].append(w.n)
                vals["beta_r"].append(w.beta_r)
                for v in ("chi", "beta", "phi", "alpha", "theta"):
                    vals[f"{v}_mean"].append(w.kinematics.mean(v))
                    vals[f"{v}_pp"].append(w.quality.pp[v])
            self._bounds = {k: (float(min(x)), float(max(x))) for k, x in vals.items()}
        return dict(self._bounds)

    @property
    def table(self) -> Table:
        """Tidy table: one row per wingstroke (kept and excluded) and parameter."""
        rows = []
        for w in self.all:
            tab = w.as_array()
            q = w.quality
            for i, v in enumerate(VARIABLES):
                row: dict[str, Any] = {
                    "source": w.source,
                    "wingstroke": w.index,
                    "t0_s": w.t0,
                    "n_Hz": w.n,
                    "beta_r_rad": w.beta_r,
                    "beta_body_rad": w.beta_body,
                    "kept": w.kept,
                    "reason": "; ".join(w.reasons),
                    "variable": v,
                    "unit": UNITS[v],
                }
                row.update({c: float(tab[i, j]) for j, c in enumerate(fourier.COEFF_NAMES)})
                row.update(
                    {
                        "mean": float(tab[i, 0]),
                        "pp": q.pp[v],
                        "rms": q.rms[v],
                        "r2": q.r2[v],
                        "mismatch": q.mismatch[v],
                        "mismatch_se": q.mismatch_se[v],
                        "n_samples": q.n_samples,
                        "interpolated": q.interpolated,
                    }
                )
                rows.append(row)
        return Table(rows, TABLE_COLUMNS)

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write :attr:`table` to ``path`` (atomic)."""
        return self.table.to_csv(path)

    def __len__(self) -> int:
        return len(self.all)

    def __repr__(self) -> str:
        head = (
            f"KinematicsSet({self.name!r}: {len(self.wingstrokes)} wingstroke(s) kept, "
            f"{len(self.excluded)} excluded, {len(self.sources)} recording(s)"
        )
        if self.wingstrokes:
            lo, hi = self.bounds["n"]
            m = self.mean
            head += (
                f"; n={m.n:.4g} Hz [{lo:.4g}, {hi:.4g}], "
                f"beta_r={np.degrees(m.beta_r):.3g} deg, "
                f"phi_pp={np.degrees(m.pp('phi')):.4g} deg"
            )
        return head + ")"


# =================================================================================================
# Extraction
# =================================================================================================
def _series_at(c: Array, s: Array, derivative: int = 0) -> Array:
    """Series with per-row coefficients ``c`` (M, 7) at per-row phases ``s`` (M,), n = 1."""
    k = np.arange(1, fourier.ORDER + 1)
    om = 2.0 * np.pi * k
    ph = np.multiply.outer(s, om) + derivative * np.pi / 2.0
    out = np.sum(om**derivative * (c[:, 1:4] * np.cos(ph) + c[:, 4:7] * np.sin(ph)), axis=-1)
    return out + (c[:, 0] if derivative == 0 else 0.0)


def _extremum(
    c: Array, sign: float, lo: float = 0.0, hi: float = 1.0, samples: int = 256
) -> tuple[Array, Array]:
    """Phase and value of the max (sign=+1) or min (-1) of each row's series on [lo, hi)."""
    s = lo + (hi - lo) * np.arange(samples) / samples
    x = sign * fourier.series(c, 1.0, s)
    i = np.argmax(x, axis=1)
    s0 = s[i].copy()
    best = x[np.arange(len(i)), i]
    h = (hi - lo) / samples
    for _ in range(4):
        d1 = sign * _series_at(c, s0, 1)
        d2 = sign * _series_at(c, s0, 2)
        step = np.where(d2 < 0, -d1 / np.where(d2 < 0, d2, -1.0), 0.0)
        s0 = s0 + np.clip(step, -h, h)
    val = sign * _series_at(c, s0, 0)
    better = val >= best
    return np.where(better, s0, s[i]), sign * np.where(better, val, best)


def _peak_to_peak(c: Array) -> Array:
    """p-p of each row's series (M, 7) over one period."""
    return _extremum(c, 1.0)[1] - _extremum(c, -1.0)[1]


def _onsets(phi: Array, valid: NDArray[np.bool_], *, hysteresis: float = 0.3) -> Array:
    """Sub-frame indices of the phi maxima that start wingstrokes (onsets of the downstroke).

    A Schmitt trigger with thresholds ``mid +- hysteresis * amp`` (mid, amp from the 5th/95th
    percentiles) splits phi into up and down half-cycles; each "up" stretch bounded by "down"
    ones on both sides holds one maximum, refined to a fraction of a frame by a least-squares
    quartic through the frames within +-25 % of a period of it (the vertex bias of a parabola
    over such a window would vary with the sampling phase).
    """
    idx = np.flatnonzero(valid)
    if idx.size < 5:
        return np.zeros(0)
    x = phi[idx]
    p5, p95 = np.percentile(x, [5, 95])
    mid, amp = 0.5 * (p5 + p95), 0.5 * (p95 - p5)
    if not amp > 0:
        return np.zeros(0)
    state = np.zeros(x.size, np.int8)
    state[x > mid + hysteresis * amp] = 1
    state[x < mid - hysteresis * amp] = -1
    nz = np.flatnonzero(state)
    if nz.size == 0:
        return np.zeros(0)
    st = state[nz]
    change = np.flatnonzero(np.diff(st)) + 1
    starts = np.concatenate([[0], change])
    seg_state = st[starts]
    seg_begin = nz[starts]  # first sample of each run
    peaks = []
    for j in range(1, len(starts) - 1):
        if seg_state[j] != 1:
            continue
        a, b = seg_begin[j - 1], seg_begin[j + 1]  # from the "down" run before
        peaks.append(a + int(np.argmax(x[a:b])))
    if len(peaks) < 2:
        return idx[np.array(peaks, dtype=int)].astype(float) if peaks else np.zeros(0)
    peaks_a = np.array(peaks)
    period = float(np.median(np.diff(peaks_a)))
    m = int(max(3, round(0.25 * period)))
    ok = (peaks_a - m >= 0) & (peaks_a + m < x.size)
    peaks_a = peaks_a[ok]
    k = np.arange(-m, m + 1, dtype=float) / m
    pinv = np.linalg.pinv(np.vander(k, 5, increasing=True))  # quartic in k/m
    c = x[peaks_a[:, None] + np.arange(-m, m + 1)[None, :]] @ pinv.T
    s = np.zeros(peaks_a.size)
    for _ in range(12):  # Newton on the slope
        d1 = c[:, 1] + s * (2 * c[:, 2] + s * (3 * c[:, 3] + s * 4 * c[:, 4]))
        d2 = 2 * c[:, 2] + s * (6 * c[:, 3] + s * 12 * c[:, 4])
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(d2 < 0, s - d1 / d2, s)
        s = np.clip(s, -0.5, 0.5)
    return idx[peaks_a].astype(float) + s * m


def _derivative(x: Array, dt: float) -> Array:
    """Five-point central difference along axis 0 (4th order; np.gradient at the two ends).

    Its gain at frequency f is ``(8 sin(wdt) - sin(2wdt)) / (6 wdt)``, ``w = 2 pi f``: 0.998 at
    the 3rd harmonic of a 39 Hz wingbeat at 2000 fps (a plain central difference: 0.978).
    """
    out = np.gradient(x, dt, axis=0)
    if x.shape[0] >= 5:
        out[2:-2] = (x[:-4] - 8.0 * x[1:-3] + 8.0 * x[3:-1] - x[4:]) / (12.0 * dt)
    return out


def _per_frame(pos: Mapping[str, Array], g: Array, wind: Array, fps: float) -> dict[str, Array]:
    """Heading-free per-frame quantities in the file frame: x_l, chi, tip and trailing edge
    relative to the COM, COM velocity relative to the air, and the COM's displacement relative
    to the air (``thorax - wind t``, from an arbitrary origin)."""
    xl, _ = _unit(pos["head"] - pos["thorax"])
    up = xl @ g
    chi = np.arctan2(-up, np.linalg.norm(xl - up[:, None] * g, axis=1))
    t = np.arange(xl.shape[0]) / fps
    return {
        "xl": xl,
        "chi": chi,
        "tip": pos["wingtip"] - pos["thorax"],
        "te": pos["trailing_edge"] - pos["thorax"],
        "vel": _derivative(pos["thorax"], 1.0 / fps) - wind,
        "com": pos["thorax"] - np.outer(t, wind),
    }


def _heading_frames(xl: Array, g: Array, w: Array) -> Array:
    """Per wingstroke, a constant body-attached frame (K, 3, 3), columns x_b, y_b, z_b in the
    file frame, x_b the weighted mean horizontal direction of the body axis; xl (K, L, 3)."""
    horiz, _ = _unit(xl - (xl @ g)[..., None] * g)
    xb = np.einsum("kl,kli->ki", w, horiz)
    xb = xb - (xb @ g)[:, None] * g
    xb = xb / np.linalg.norm(xb, axis=-1, keepdims=True)
    return np.stack([xb, np.cross(g, xb), np.broadcast_to(g, xb.shape)], axis=-1)


def _in_b(q: Mapping[str, Array], idx: Array, rb: Array, hinge_l: Array) -> dict[str, Array]:
    """chi, tip and trailing edge relative to the held hinge, u, v, w and the COM displacement,
    in each wingstroke's frame b: idx (K, L) frame indices, rb (K, 3, 3)."""
    chi = q["chi"][idx]
    hb = frames.rotate(frames.r_lb(chi), hinge_l)  # hinge in b

    def rot(v: Array) -> Array:
        return np.einsum("kli,kij->klj", v, rb)

    vb = rot(q["vel"][idx])
    return {
        "chi": chi,
        "d": rot(q["tip"][idx]) - hb,
        "te": rot(q["te"][idx]) - hb,
        "u": vb[..., 0],
        "v": vb[..., 1],
        "w": vb[..., 2],
        "com": rot(q["com"][idx]),
    }


def _held(pos: Mapping[str, Array], rl: Array, role: str) -> Array:
    """Mean position of ``role`` in the body-long frame l, m."""
    return np.einsum("nji,nj->ni", rl, pos[role] - pos["thorax"]).mean(axis=0)


def _wls(x: Array, y: Array, w: Array) -> tuple[Array, Array, Array]:
    """Batched weighted least squares by the normal equations (the designs are well scaled).

    x (K, L, p), y (K, L, m), w (K, L) -> coefficients (K, p, m), residuals (K, L, m) and the
    diagonal of ``(X^T W X)^-1`` (K, p).
    """
    xw = x * w[..., None]
    gram = np.einsum("klp,klq->kpq", xw, x)
    inv = np.linalg.inv(gram)
    coef = inv @ np.einsum("klp,klm->kpm", xw, y)
    resid = y - x @ coef
    return coef, resid, np.diagonal(inv, axis1=1, axis2=2)


def _end_values(
    q: Mapping[str, Array],
    centre: Array,
    m: int,
    rb: Array,
    hinge_l: Array,
    bb: Array,
    br: Array,
    ref: Array,
) -> tuple[Array, Array]:
    """Values of the five angles and slopes of the COM displacement (u, w) at sub-frame
    positions ``centre`` (K,), from least-squares quadratics through frames within +-m, in each
    wingstroke's frame and plane; and the factor (K, 7) that turns a per-frame noise variance
    into the variance of each estimate, and the quadratics' residual sums of squares (K, 7).
    ``ref`` (K, 5): angle values near which to put the branch of phi and alpha."""
    j = np.rint(centre).astype(int)[:, None] + np.arange(-m, m + 1)[None, :]
    qq = _in_b(q, j, rb, hinge_l)
    beta = bb[:, None] - qq["chi"]
    phi, theta, alpha = wing_angles(qq["d"], qq["te"], beta, br[:, None])
    ang = np.stack([qq["chi"], beta, phi, theta, alpha], axis=-1)
    ang = ang - 2 * np.pi * np.round((ang - ref[:, None, :]) / (2 * np.pi)) * np.array(
        [0.0, 0.0, 1.0, 0.0, 1.0]
    )
    x = (j - centre[:, None]).astype(float)
    design = np.stack([np.ones_like(x), x, x * x], axis=-1)
    y = np.concatenate([ang, qq["com"][..., [0, 2]]], axis=-1)
    c, r, dinv = _wls(design, y, np.ones_like(x))
    value = np.concatenate([c[:, 0, :5], c[:, 1, 5:]], axis=-1)  # angles; slope per frame
    factor = np.concatenate(
        [np.repeat(dinv[:, :1], 5, axis=1), np.repeat(dinv[:, 1:2], 2, axis=1)], axis=-1
    )
    return value, factor, (r**2).sum(axis=1)


def _fit_wingstrokes(
    ph: Array,
    n: Array,
    w: Array,
    ang_raw: Array,
    ang_sm: Array,
    com_raw: Array,
    com_sm: Array,
    vel_sm: Array,
    fit_smoothed: bool,
) -> dict[str, Array]:
    """Fourier fits and fit-quality figures of K wingstrokes at once.

    ``ph`` (K, L) is the phase ``(t - t_start) n`` of each sample, ``w`` its weight (0 for
    padding). Angles (chi, beta, phi, theta, alpha) are fitted directly. The speeds u, w are
    fitted in position space: the COM's displacement relative to the air along ``x_b`` and
    ``z_b`` is fitted by ``c + a0 t + sum (a_k sin(k om t) - b_k cos(k om t)) / (k om)``, whose
    derivative is the speed series ``[a0..b3]`` (no numerical differentiation; optimal for
    white digitising noise). ``noise_var`` (K, 7): the per-frame noise variance of each
    unsmoothed waveform (speeds: of the COM displacement, m^2), from the residuals. RMS and R^2:
    the series fitted to the smoothed waveforms (speeds: the 5-point derivative of the smoothed
    COM) and their residuals.
    """
    k = 2.0 * np.pi * np.arange(1, 4)
    arg = ph[..., None] * k  # (K, L, 3)
    cos, sin = np.cos(arg), np.sin(arg)
    one = np.ones_like(ph)[..., None]
    design = np.concatenate([one, cos, sin], axis=-1)  # (K, L, 7)
    integ = np.concatenate([one, ph[..., None], sin / k, -cos / k], axis=-1)  # x n, see below
    c_ang = _wls(design, ang_sm if fit_smoothed else ang_raw, w)[0]  # (K, 7, 5)
    c_com = _wls(integ, com_sm if fit_smoothed else com_raw, w)[0][:, 1:] * n[:, None, None]
    # per-frame noise variance of the unsmoothed waveforms, from the fits' residuals
    wsum = w.sum(axis=-1)[:, None]
    dof = np.maximum(wsum - design.shape[-1], 1.0)
    noise_var = np.concatenate(
        [
            np.einsum("kl,klm->km", w, _wls(design, ang_raw, w)[1] ** 2) / dof,
            np.einsum("kl,klm->km", w, _wls(integ, com_raw, w)[1] ** 2) / (dof - 1.0),
        ],
        axis=-1,
    )
    coef = np.concatenate([c_ang, c_com], axis=-1).transpose(0, 2, 1)  # (K, 7 vars, 7 coeffs)
    y_sm = np.concatenate([ang_sm, vel_sm], axis=-1)
    _, resid, _ = _wls(design, y_sm, w)
    ssres = np.einsum("kl,klm->km", w, resid**2)
    rms = np.sqrt(ssres / wsum)
    ybar = np.einsum("kl,klm->km", w, y_sm) / wsum
    sstot = np.einsum("kl,klm->km", w, (y_sm - ybar[:, None, :]) ** 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        r2 = np.where(sstot > 0, 1.0 - ssres / sstot, np.nan)
    return {"coef": coef, "rms": rms, "r2": r2, "noise_var": noise_var}


def extract_kinematics(
    tracks: LandmarkTracks,
    *,
    smoothing: int = 10,
    fit_smoothed: bool = False,
    periodicity: PeriodicityTest | None = None,
    name: str | None = None,
) -> KinematicsSet:
    """Wingstroke-by-wingstroke Fourier kinematics from landmark tracks.

    Parameters
    ----------
    tracks : LandmarkTracks
        From :func:`mothbem.read_landmarks` (or
        :func:`mothbem.tracks.tracks.tracks_from_arrays`).
    smoothing : int
        Moving-average window, frames (the SI's 10; 1 = none). Used to find wingstrokes and to
        judge periodicity; see ``fit_smoothed``.
    fit_smoothed : bool
        Fit the Fourier series to the smoothed tracks (the SI's procedure; the moving average
        attenuates the harmonics by :func:`mothbem.tracks.smoothing.moving_average_gain`) instead of
        the unsmoothed ones (default; unbiased).
    periodicity : PeriodicityTest, optional
        The test that excludes non-periodic wingstrokes (default :class:`PeriodicityTest()`).
    name : str, optional
        Label of the result (default the tracks' source).

    Returns
    -------
    KinematicsSet

    Raises
    ------
    ValueError
        Naming the file, landmark and frames: the tip coincides with the hinge, the trailing
        edge lies on the span axis, the head coincides with the thorax, the body axis is
        vertical, the file is left-handed (or the hinges swapped), or the recording holds no
        complete wingstroke.

    Notes
    -----
    The steps and conventions are listed in the module docstring (:mod:`mothbem.kinematics.extract`).
    """
    if not isinstance(tracks, LandmarkTracks):
        raise InputError(
            f"tracks must be LandmarkTracks (from read_landmarks), got {type(tracks).__name__}"
        )
    smoothing = positive_int("smoothing", smoothing)
    if not isinstance(fit_smoothed, (bool, np.bool_)):
        raise InputError(f"fit_smoothed must be True or False, got {fit_smoothed!r}")
    test = periodicity if periodicity is not None else PeriodicityTest()
    if not isinstance(test, PeriodicityTest):
        raise InputError(f"periodicity must be a PeriodicityTest, got {type(test).__name__}")
    src = tracks.source
    pos = tracks.positions
    frames = tracks.frames
    nfr = tracks.n_frames
    fps = tracks.fps
    g = tracks.gravity
    names = tracks.names
    half = (moving_average_weights(smoothing).size - 1) // 2
    if nfr < 2 * half + 5:
        raise InputError(
            f"{src}: only {nfr} frames ({frames[0]}-{frames[-1]}), too few for a "
            f"{smoothing}-frame moving average and one wingstroke"
        )

    # -- checks on the raw geometry -----------------------------------------------------------
    dist = np.linalg.norm(pos["wingtip"] - pos["hinge_right"], axis=1)
    med = float(np.median(dist))
    close = dist < 0.1 * med if med > 0 else np.ones(nfr, bool)
    if close.any():
        raise InputError(
            f"{src}: wing tip {names['wingtip']!r} coincides with the hinge "
            f"{names['hinge_right']!r} (closer than 10 % of the median hinge-tip "
            f"distance, {1e3 * med:.3g} mm) in frame(s) "
            f"{frames_text(frames[close].tolist())}"
        )
    body_len = np.linalg.norm(pos["head"] - pos["thorax"], axis=1)
    bmed = float(np.median(body_len))
    bad = body_len < 0.1 * bmed if bmed > 0 else np.ones(nfr, bool)
    if bad.any():
        raise InputError(
            f"{src}: head {names['head']!r} coincides with the thorax "
            f"{names['thorax']!r} in frame(s) {frames_text(frames[bad].tolist())}"
        )
    xl = pos["head"] - pos["thorax"]
    sin_up = np.abs(xl @ g) / body_len
    vertical = sin_up > np.cos(np.radians(1.0))
    if vertical.any():
        raise InputError(
            f"{src}: the body axis ({names['thorax']!r} -> {names['head']!r}) is "
            f"within 1 deg of vertical in frame(s) "
            f"{frames_text(frames[vertical].tolist())}; its horizontal "
            "direction x_b is undefined"
        )
    fr_raw = body_frames(pos["head"], pos["thorax"], g)

    # -- body-fixed landmarks held at their mean position in l --------------------------------
    hinge_l = _held(pos, fr_raw.l, "hinge_right")
    head_l = _held(pos, fr_raw.l, "head")
    if "hinge_left" in pos:
        left_l = _held(pos, fr_raw.l, "hinge_left")
        if not hinge_l[1] > left_l[1]:
            raise InputError(
                f"{src}: the right hinge {names['hinge_right']!r} is not to the "
                f"right of the left hinge {names['hinge_left']!r} (y_l "
                f"{1e3 * hinge_l[1]:.3g} mm vs {1e3 * left_l[1]:.3g} mm): the "
                "file's frame is left-handed or the hinges are swapped"
            )

    raw = _per_frame(pos, g, tracks.wind, fps)
    sl = slice(half, nfr - half)
    sm_part = _per_frame(
        {r: moving_average(p, smoothing)[sl] for r, p in pos.items()}, g, tracks.wind, fps
    )
    sm: dict[str, Array] = {}
    for k, v in sm_part.items():
        full = np.full((nfr,) + v.shape[1:], np.nan)
        full[sl] = v
        sm[k] = full
    valid = np.zeros(nfr, bool)
    valid[half + 2 : nfr - half - 2] = True  # smoothed and a 5-point derivative inside

    # -- trailing edge on the span axis? (relative to the held hinge, whole recording) --------
    all_idx = np.arange(nfr)[None, :]
    all_w = np.ones((1, nfr))
    rb0 = _heading_frames(raw["xl"][all_idx], g, all_w)
    q0 = _in_b(raw, all_idx, rb0, hinge_l)
    dn = np.linalg.norm(q0["d"][0], axis=1)
    off_axis = np.linalg.norm(np.cross(q0["te"][0], q0["d"][0] / dn[:, None]), axis=1)
    on_axis = off_axis < 1e-3 * float(np.median(dn))
    if on_axis.any():
        raise InputError(
            f"{src}: the trailing-edge point {names['trailing_edge']!r} lies on the "
            f"span axis (the line from hinge {names['hinge_right']!r} to tip "
            f"{names['wingtip']!r}) in frame(s) "
            f"{frames_text(frames[on_axis].tolist())}; alpha is undefined"
        )

    # -- preliminary plane over the whole recording, onsets of the downstroke ----------------
    bb0, br0, _ = _fit_planes(q0["d"], q0["chi"], all_w)
    qs0 = _in_b(sm, np.arange(half, nfr - half)[None, :], rb0, hinge_l)
    phi0 = np.full(nfr, np.nan)
    phi0[sl] = wing_angles(qs0["d"][0], None, bb0[0] - qs0["chi"][0], br0[0])[0]
    onsets = _onsets(phi0, valid)
    if onsets.size < 2:
        raise InputError(
            f"{src}: frames {frames[0]}-{frames[-1]} ({nfr} frames at {fps:g} fps) "
            f"hold no complete wingstroke: found {onsets.size} onset(s) of the "
            f"downstroke (maxima of phi, wing tip {names['wingtip']!r}); need at "
            "least two"
        )

    # -- all wingstrokes at once: samples (K, L), zero weights pad the shorter ones -----------
    a, b = onsets[:-1], onsets[1:]  # sub-frame indices
    i0 = np.ceil(a - 0.5).astype(int)
    i1 = np.floor(b + 0.5).astype(int)
    width = int(np.max(i1 - i0)) + 1
    raw_idx = i0[:, None] + np.arange(width)[None, :]
    wgt = np.clip(
        np.minimum(raw_idx + 0.5, b[:, None]) - np.maximum(raw_idx - 0.5, a[:, None]), 0.0, 1.0
    )
    mask = wgt > 0
    idx = np.where(mask, raw_idx, i0[:, None])  # padding repeats a real frame
    n = fps / (b - a)
    ph = (idx - a[:, None]) / (b - a)[:, None]  # phase in the wingstroke
    rb = _heading_frames(raw["xl"][idx], g, wgt)
    qr = _in_b(raw, idx, rb, hinge_l)
    qs = _in_b(sm, idx, rb, hinge_l)
    bb, br, plane_rms = _fit_planes(qr["d"], qr["chi"], wgt)
    ang = []
    for q in (qr, qs):
        beta = bb[:, None] - q["chi"]
        phi, theta, alpha = wing_angles(q["d"], q["te"], beta, br[:, None])
        phi = np.unwrap(phi, axis=1)
        alpha = np.unwrap(alpha, axis=1)
        alpha = alpha - 2 * np.pi * np.round(
            (wgt * alpha).sum(1, keepdims=True) / wgt.sum(1, keepdims=True) / (2 * np.pi)
        )
        ang.append(np.stack([q["chi"], beta, phi, theta, alpha], axis=-1))
    fit = _fit_wingstrokes(
        ph,
        n,
        wgt,
        ang[0],
        ang[1],
        qr["com"][..., [0, 2]],
        qs["com"][..., [0, 2]],
        np.stack([qs["u"], qs["w"]], axis=-1),
        fit_smoothed,
    )
    # end-minus-start mismatch of each waveform (PeriodicityTest)
    m_end = max(3, int(round(test.window * float(np.median(b - a)))))
    ref = (wgt[..., None] * ang[0]).sum(axis=1) / wgt.sum(axis=1)[:, None]
    v0, f0, ss0 = _end_values(raw, a, m_end, rb, hinge_l, bb, br, ref)
    v1, f1, ss1 = _end_values(raw, b, m_end, rb, hinge_l, bb, br, ref)
    local_var = (ss0 + ss1) / (2 * (2 * m_end + 1) - 6)  # noise near the ends
    speed = np.concatenate([np.ones(5), np.array([fps, fps])])  # slopes per frame -> m/s
    mismatch = (v1 - v0) * speed
    mismatch_se = np.sqrt(np.maximum(fit["noise_var"], local_var) * (f0 + f1)) * speed
    interp = ~(tracks.digitised["wingtip"] & tracks.digitised["trailing_edge"])
    wsum = wgt.sum(axis=1)
    interp_frac = (wgt * interp[idx]).sum(axis=1) / wsum
    sideslip = (wgt * qr["v"]).sum(axis=1) / wsum

    # -- onset refinement (max of the fitted phi), p-p, periodicity tests -------------------
    order = fourier.N_COEFFS
    coefs = fit["coef"]  # (K, 7 vars, 7 coeffs)
    s_star, _ = _extremum(coefs[:, _IX["phi"]], 1.0, -0.25, 0.25, samples=128)
    coefs = fourier.phase_shift(coefs, np.broadcast_to(s_star[:, None], coefs.shape[:2]))
    pp = _peak_to_peak(coefs.reshape(-1, order)).reshape(coefs.shape[:2])
    out: list[Wingstroke] = []
    for k in range(a.size):
        ppd = dict(zip(VARIABLES, pp[k].tolist()))
        rmsd = dict(zip(VARIABLES, fit["rms"][k].tolist()))
        mmd = dict(zip(VARIABLES, mismatch[k].tolist()))
        sed = dict(zip(VARIABLES, mismatch_se[k].tolist()))
        r2d = dict(zip(VARIABLES, fit["r2"][k].tolist()))
        reasons = test.reasons(ppd, mmd, rmsd, sed)
        quality = FitQuality(
            rms=rmsd,
            r2=r2d,
            mismatch=mmd,
            mismatch_se=sed,
            pp=ppd,
            n_samples=int(mask[k].sum()),
            interpolated=float(interp_frac[k]),
            plane_rms=float(plane_rms[k]),
            sideslip=float(sideslip[k]),
        )
        kin = Kinematics.from_array(float(n[k]), float(br[k]), coefs[k], name=f"{src} #{k}")
        used = idx[k][mask[k]]
        out.append(
            Wingstroke(
                kinematics=kin,
                t0=float((frames[0] + a[k]) / fps + s_star[k] / n[k]),
                n=float(n[k]),
                beta_r=float(br[k]),
                beta_body=float(bb[k]),
                quality=quality,
                kept=not reasons,
                reasons=reasons,
                index=k,
                source=src,
                frames=(int(frames[used[0]]), int(frames[used[-1]])),
            )
        )

    # -- per-frame smoothed series -------------------------------------------------------------
    series: dict[str, Array] = {"t": tracks.t, "chi": sm["chi"]}
    sm_ang = ang[1]
    per = {
        "beta": sm_ang[..., 1],
        "phi": sm_ang[..., 2],
        "theta": sm_ang[..., 3],
        "alpha": sm_ang[..., 4],
        "u": qs["u"],
        "v": qs["v"],
        "w": qs["w"],
    }
    for v, x in per.items():
        arr = np.full(nfr, np.nan)
        arr[idx[mask]] = x[mask]
        series[v] = arr
    ws_index = np.full(nfr, -1)
    ws_index[idx[mask]] = np.broadcast_to(np.arange(a.size)[:, None], idx.shape)[mask]
    series["wingstroke"] = ws_index
    settings = {
        "smoothing": smoothing,
        "fit_smoothed": fit_smoothed,
        "periodicity": test,
        "hinge_l": hinge_l,
        "head_l": head_l,
        "smoothing_gain": moving_average_gain(float(np.mean(n)) * np.arange(1, 4), smoothing, fps),
    }
    return KinematicsSet(out, name=name or src, series=series, sources=[src], settings=settings)


def average_kinematics(
    sets: Sequence[KinematicsSet], *, name: str | None = None, weight: str = "wingstroke"
) -> KinematicsSet:
    """Pool the wingstrokes of several individuals (recordings) of a species.

    Parameters
    ----------
    sets : sequence of KinematicsSet
        One per individual or recording (from :func:`extract_kinematics`).
    name : str, optional
        Label, e.g. the species code.
    weight : {"wingstroke", "individual"}
        ``mean`` weighs every kept wingstroke equally (the SI: "averaged ... over all
        wingstrokes across all individual moths"), or every individual equally.

    Returns
    -------
    KinematicsSet
        All wingstrokes (each keeps its ``source``); ``mean`` and ``bounds`` over the kept ones.
    """
    sets = list(sets)
    if not sets or not all(isinstance(s, KinematicsSet) for s in sets):
        raise InputError("average_kinematics needs a non-empty sequence of KinematicsSet")
    strokes = [w for s in sets for w in s.all]
    sources = list(dict.fromkeys(src for s in sets for src in s.sources))
    label = name or " + ".join(s.name for s in sets)
    return KinematicsSet(
        strokes, name=label, weight=weight, sources=sources, groups=[s.all for s in sets]
    )


__all__ = [
    "BOUND_NAMES",
    "DEFAULT_FLOORS",
    "BodyFrames",
    "body_frames",
    "StrokePlane",
    "fit_stroke_plane",
    "wing_angles",
    "PeriodicityTest",
    "FitQuality",
    "Wingstroke",
    "Table",
    "KinematicsSet",
    "extract_kinematics",
    "average_kinematics",
]
