"""Kinematics from 3-D landmark tracks (SI sections D, G, H; docs/model.md sections 1-2).

One job: :class:`~mothbem.tracks.tracks.LandmarkTracks` in, per-wingstroke and mean
:class:`~mothbem.kinematics.series.Kinematics` out. The steps, in order:

1. **Smoothing.** A centred moving average of ``smoothing`` frames (the SI's 10;
   :func:`mothbem.tracks.smoothing.moving_average`) is applied to the tracks. The smoothed tracks
   are used to *find* the wingstrokes and to judge each waveform's periodicity and fit quality. The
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
   :func:`mothbem.conventions.fourier.design_matrix`), samples weighted by the part of their
   frame interval inside the wingstroke, so a period that is not a whole number of frames is
   covered exactly once. The time origin ``t0`` is then moved to the maximum of the fitted phi
   series (:func:`mothbem.conventions.fourier.extremum`, a sub-frame refinement of the onset;
   the coefficients are phase-rotated accordingly), and each series' peak-to-peak is
   :func:`mothbem.conventions.fourier.peak_to_peaks`'.
9. **Periodicity test** (:class:`PeriodicityTest`): the end-minus-start mismatch of each
   waveform, and the fit residual of the smoothed waveform; wingstrokes that fail are kept
   aside in ``excluded`` with the reasons.
10. **Averaging**: :attr:`KinematicsSet.mean` averages the coefficients (i.e. the waveforms in
    normalised time) and ``n``, ``beta_r`` over the kept wingstrokes;
    :func:`average_kinematics` pools individuals of a species. ``bounds`` are the min/max over
    kept wingstrokes of the trim unknowns.

The frames, planes and angles of steps 2, 6 and 7 are :mod:`mothbem.kinematics.frames_fit`; the
results of steps 9 and 10 are :mod:`mothbem.kinematics.wingstrokes`. Their public names are
importable from here too.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.plausibility import check_plausible
from mothbem._util.text import frames_text
from mothbem._util.validate import positive_int
from mothbem.conventions import fourier, frames
from mothbem.exceptions import InputError, PlausibilityWarning
from mothbem.kinematics.frames_fit import (
    BodyFrames,
    StrokePlane,
    body_frames,
    fit_planes,
    fit_stroke_plane,
    unit_vectors,
    wing_angles,
)
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.kinematics.wingstrokes import (
    BOUND_NAMES,
    DEFAULT_FLOORS,
    FitQuality,
    KinematicsSet,
    PeriodicityTest,
    Table,
    Wingstroke,
    average_kinematics,
    flap_reason,
)
from mothbem.provenance import Provenance
from mothbem.tracks.smoothing import moving_average, moving_average_gain, moving_average_weights
from mothbem.tracks.tracks import LandmarkTracks

Array = NDArray[np.float64]
Index = NDArray[np.integer[Any]]


_IX = {v: i for i, v in enumerate(VARIABLES)}


# =================================================================================================
# Helpers, vectorised over frames and wingstrokes
# =================================================================================================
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
    xl, _ = unit_vectors(pos["head"] - pos["thorax"])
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
    horiz, _ = unit_vectors(xl - (xl @ g)[..., None] * g)
    xb = np.einsum("kl,kli->ki", w, horiz)
    xb = xb - (xb @ g)[:, None] * g
    xb = xb / np.linalg.norm(xb, axis=-1, keepdims=True)
    return np.stack([xb, np.cross(g, xb), np.broadcast_to(g, xb.shape)], axis=-1)


def _in_b(q: Mapping[str, Array], idx: Index, rb: Array, hinge_l: Array) -> dict[str, Array]:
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
) -> tuple[Array, Array, Array]:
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


# =================================================================================================
# The pipeline, one function a step of the module docstring
# =================================================================================================
@dataclass(frozen=True, eq=False)
class _Samples:
    """The frames of K wingstrokes at once, (K, L) arrays; zero weights pad the shorter ones.

    ``a``, ``b`` (K,): sub-frame indices of each wingstroke's start and end; ``idx``: frame
    indices (padding repeats a real frame); ``wgt``: the part of each frame interval inside the
    wingstroke; ``mask``: ``wgt > 0``; ``n`` (K,): frequency, Hz; ``ph``: phase in the
    wingstroke.
    """

    a: Array
    b: Array
    idx: Index
    wgt: Array
    mask: NDArray[np.bool_]
    n: Array
    ph: Array


@dataclass(frozen=True, eq=False)
class _Planes:
    """Per wingstroke: the constant frame ``b`` (K, 3, 3), the stroke plane (K,) and the
    per-sample quantities in ``b`` of the unsmoothed (``qr``) and smoothed (``qs``) tracks, with
    their angles chi, beta, phi, theta, alpha (K, L, 5)."""

    rb: Array
    bb: Array
    br: Array
    rms: Array
    qr: dict[str, Array]
    qs: dict[str, Array]
    ang_raw: Array
    ang_sm: Array


def _check_arguments(
    tracks: LandmarkTracks, smoothing: int, fit_smoothed: bool, periodicity: PeriodicityTest | None
) -> tuple[int, PeriodicityTest]:
    """The arguments of :func:`extract_kinematics`, checked: the window and the test."""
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
    half = (moving_average_weights(smoothing).size - 1) // 2
    nfr, fr = tracks.n_frames, tracks.frames
    if nfr < 2 * half + 5:
        raise InputError(
            f"{tracks.source}: only {nfr} frames ({fr[0]}-{fr[-1]}), too few for a "
            f"{smoothing}-frame moving average and one wingstroke"
        )
    return smoothing, test


def _check_raw_geometry(tracks: LandmarkTracks) -> None:
    """Step 2's preconditions on the raw tracks: the tip away from the hinge, the head away from
    the thorax, the body axis not vertical (each error names the frames)."""
    src, pos, fr, names = tracks.source, tracks.positions, tracks.frames, tracks.names
    nfr = tracks.n_frames
    dist = np.linalg.norm(pos["wingtip"] - pos["hinge_right"], axis=1)
    med = float(np.median(dist))
    close = dist < 0.1 * med if med > 0 else np.ones(nfr, bool)
    if close.any():
        raise InputError(
            f"{src}: wing tip {names['wingtip']!r} coincides with the hinge "
            f"{names['hinge_right']!r} (closer than 10 % of the median hinge-tip "
            f"distance, {1e3 * med:.3g} mm) in frame(s) "
            f"{frames_text(fr[close].tolist())}"
        )
    body_len = np.linalg.norm(pos["head"] - pos["thorax"], axis=1)
    bmed = float(np.median(body_len))
    bad = body_len < 0.1 * bmed if bmed > 0 else np.ones(nfr, bool)
    if bad.any():
        raise InputError(
            f"{src}: head {names['head']!r} coincides with the thorax "
            f"{names['thorax']!r} in frame(s) {frames_text(fr[bad].tolist())}"
        )
    xl = pos["head"] - pos["thorax"]
    sin_up = np.abs(xl @ tracks.gravity) / body_len
    vertical = sin_up > np.cos(np.radians(1.0))
    if vertical.any():
        raise InputError(
            f"{src}: the body axis ({names['thorax']!r} -> {names['head']!r}) is "
            f"within 1 deg of vertical in frame(s) "
            f"{frames_text(fr[vertical].tolist())}; its horizontal "
            "direction x_b is undefined"
        )


def _held_landmarks(tracks: LandmarkTracks) -> tuple[Array, Array]:
    """Step 3: the right hinge and the head at their mean positions in ``l`` (m), after the
    handedness check against the left hinge."""
    pos, names = tracks.positions, tracks.names
    rl = body_frames(pos["head"], pos["thorax"], tracks.gravity).l
    hinge_l = _held(pos, rl, "hinge_right")
    head_l = _held(pos, rl, "head")
    if "hinge_left" in pos:
        left_l = _held(pos, rl, "hinge_left")
        if not hinge_l[1] > left_l[1]:
            raise InputError(
                f"{tracks.source}: the right hinge {names['hinge_right']!r} is not to the "
                f"right of the left hinge {names['hinge_left']!r} (y_l "
                f"{1e3 * hinge_l[1]:.3g} mm vs {1e3 * left_l[1]:.3g} mm): the "
                "file's frame is left-handed or the hinges are swapped"
            )
    return hinge_l, head_l


def _frame_quantities(
    tracks: LandmarkTracks, smoothing: int
) -> tuple[dict[str, Array], dict[str, Array], NDArray[np.bool_]]:
    """Steps 1 and 4: the per-frame quantities of the unsmoothed and smoothed tracks (NaN where
    the window does not fit), and the frames where the smoothed ones and a 5-point derivative
    of them are defined."""
    pos, g, wind, fps = tracks.positions, tracks.gravity, tracks.wind, tracks.fps
    nfr = tracks.n_frames
    half = (moving_average_weights(smoothing).size - 1) // 2
    raw = _per_frame(pos, g, wind, fps)
    sl = slice(half, nfr - half)
    sm_part = _per_frame(
        {r: moving_average(p, smoothing)[sl] for r, p in pos.items()}, g, wind, fps
    )
    sm: dict[str, Array] = {}
    for key, v in sm_part.items():
        full = np.full((nfr,) + v.shape[1:], np.nan)
        full[sl] = v
        sm[key] = full
    valid = np.zeros(nfr, bool)
    valid[half + 2 : nfr - half - 2] = True  # smoothed and a 5-point derivative inside
    return raw, sm, valid


def _check_trailing_edge(tracks: LandmarkTracks, q0: Mapping[str, Array]) -> None:
    """alpha is defined: the trailing edge is off the span axis in every frame (``q0``: the
    whole recording in one frame ``b``, relative to the held hinge)."""
    names = tracks.names
    dn = np.linalg.norm(q0["d"][0], axis=1)
    off_axis = np.linalg.norm(np.cross(q0["te"][0], q0["d"][0] / dn[:, None]), axis=1)
    on_axis = off_axis < 1e-3 * float(np.median(dn))
    if on_axis.any():
        raise InputError(
            f"{tracks.source}: the trailing-edge point {names['trailing_edge']!r} lies on the "
            f"span axis (the line from hinge {names['hinge_right']!r} to tip "
            f"{names['wingtip']!r}) in frame(s) "
            f"{frames_text(tracks.frames[on_axis].tolist())}; alpha is undefined"
        )


def _find_onsets(
    tracks: LandmarkTracks,
    raw: Mapping[str, Array],
    sm: Mapping[str, Array],
    valid: NDArray[np.bool_],
    hinge_l: Array,
    smoothing: int,
) -> Array:
    """Step 5: the onsets of the downstroke (sub-frame indices), maxima of the smoothed phi in a
    preliminary stroke plane over the whole recording (after :func:`_check_trailing_edge`)."""
    nfr, g = tracks.n_frames, tracks.gravity
    half = (moving_average_weights(smoothing).size - 1) // 2
    all_idx = np.arange(nfr)[None, :]
    all_w = np.ones((1, nfr))
    rb0 = _heading_frames(raw["xl"][all_idx], g, all_w)
    q0 = _in_b(raw, all_idx, rb0, hinge_l)
    _check_trailing_edge(tracks, q0)
    bb0, br0, _ = fit_planes(q0["d"], q0["chi"], all_w)
    qs0 = _in_b(sm, np.arange(half, nfr - half)[None, :], rb0, hinge_l)
    phi0 = np.full(nfr, np.nan)
    phi0[half : nfr - half] = wing_angles(qs0["d"][0], None, bb0[0] - qs0["chi"][0], br0[0])[0]
    onsets = _onsets(phi0, valid)
    if onsets.size < 2:
        fr = tracks.frames
        raise InputError(
            f"{tracks.source}: frames {fr[0]}-{fr[-1]} ({nfr} frames at "
            f"{tracks.fps:g} fps) hold no complete wingstroke: found {onsets.size} onset(s) of "
            f"the downstroke (maxima of phi, wing tip {tracks.names['wingtip']!r}); need at "
            "least two"
        )
    return onsets


def _samples(onsets: Array, fps: float) -> _Samples:
    """Step 8's sampling: every frame whose interval overlaps a wingstroke, weighted by the part
    inside it, all wingstrokes at once."""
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
    return _Samples(a=a, b=b, idx=idx, wgt=wgt, mask=mask, n=n, ph=ph)


def _angles(q: Mapping[str, Array], bb: Array, br: Array, wgt: Array) -> Array:
    """Step 7 for K wingstrokes: chi, beta, phi, theta, alpha (K, L, 5); phi and alpha
    unwrapped, alpha on the branch of its weighted mean nearest 0."""
    beta = bb[:, None] - q["chi"]
    phi, theta, alpha = wing_angles(q["d"], q["te"], beta, br[:, None])
    phi = np.unwrap(phi, axis=1)
    alpha = np.unwrap(alpha, axis=1)
    alpha = alpha - 2 * np.pi * np.round(
        (wgt * alpha).sum(1, keepdims=True) / wgt.sum(1, keepdims=True) / (2 * np.pi)
    )
    return np.stack([q["chi"], beta, phi, theta, alpha], axis=-1)


def _planes(
    tracks: LandmarkTracks,
    smp: _Samples,
    raw: Mapping[str, Array],
    sm: Mapping[str, Array],
    hinge_l: Array,
) -> _Planes:
    """Steps 2, 6 and 7 per wingstroke: its frame ``b`` (mean heading), its stroke plane (fitted
    to the unsmoothed tip) and the wing angles of the unsmoothed and smoothed tracks."""
    rb = _heading_frames(raw["xl"][smp.idx], tracks.gravity, smp.wgt)
    qr = _in_b(raw, smp.idx, rb, hinge_l)
    qs = _in_b(sm, smp.idx, rb, hinge_l)
    bb, br, rms = fit_planes(qr["d"], qr["chi"], smp.wgt)
    return _Planes(
        rb=rb,
        bb=bb,
        br=br,
        rms=rms,
        qr=qr,
        qs=qs,
        ang_raw=_angles(qr, bb, br, smp.wgt),
        ang_sm=_angles(qs, bb, br, smp.wgt),
    )


def _fit(smp: _Samples, pl: _Planes, fit_smoothed: bool) -> dict[str, Array]:
    """Step 8: the Fourier fits of every wingstroke (:func:`_fit_wingstrokes`)."""
    return _fit_wingstrokes(
        smp.ph,
        smp.n,
        smp.wgt,
        pl.ang_raw,
        pl.ang_sm,
        pl.qr["com"][..., [0, 2]],
        pl.qs["com"][..., [0, 2]],
        np.stack([pl.qs["u"], pl.qs["w"]], axis=-1),
        fit_smoothed,
    )


def _mismatch(
    tracks: LandmarkTracks,
    raw: Mapping[str, Array],
    smp: _Samples,
    pl: _Planes,
    hinge_l: Array,
    window: float,
    noise_var: Array,
) -> tuple[Array, Array]:
    """Step 9's end-minus-start mismatch of each waveform (K, 7), rad or m/s, and its standard
    error (the larger of the fit's and the end quadratics' noise estimates)."""
    fps = tracks.fps
    m_end = max(3, int(round(window * float(np.median(smp.b - smp.a)))))
    ref = (smp.wgt[..., None] * pl.ang_raw).sum(axis=1) / smp.wgt.sum(axis=1)[:, None]
    v0, f0, ss0 = _end_values(raw, smp.a, m_end, pl.rb, hinge_l, pl.bb, pl.br, ref)
    v1, f1, ss1 = _end_values(raw, smp.b, m_end, pl.rb, hinge_l, pl.bb, pl.br, ref)
    local_var = (ss0 + ss1) / (2 * (2 * m_end + 1) - 6)  # noise near the ends
    speed = np.concatenate([np.ones(5), np.array([fps, fps])])  # slopes per frame -> m/s
    mismatch = (v1 - v0) * speed
    mismatch_se = np.sqrt(np.maximum(noise_var, local_var) * (f0 + f1)) * speed
    return mismatch, mismatch_se


def _refine_onsets(coefs: Array) -> tuple[Array, Array, Array]:
    """Step 8's last part: the phase (periods) of the fitted phi's maximum within a quarter
    period of each onset, the coefficients (K, 7, 7) moved to start there, and their p-p."""
    s_star, _ = fourier.extremum(coefs[:, _IX["phi"]], 1.0, lo=-0.25, hi=0.25, samples=128)
    coefs = fourier.phase_shift(coefs, np.broadcast_to(s_star[:, None], coefs.shape[:2]))
    return s_star, coefs, fourier.peak_to_peaks(coefs)


def _wingstrokes(
    tracks: LandmarkTracks,
    smp: _Samples,
    pl: _Planes,
    fit: Mapping[str, Array],
    mismatch: tuple[Array, Array],
    test: PeriodicityTest,
) -> list[Wingstroke]:
    """Steps 8-9 assembled: each wingstroke's kinematics, quality figures and verdict."""
    src, fr, fps = tracks.source, tracks.frames, tracks.fps
    s_star, coefs, pp = _refine_onsets(fit["coef"])
    interp = ~(tracks.digitised["wingtip"] & tracks.digitised["trailing_edge"])
    wsum = smp.wgt.sum(axis=1)
    interp_frac = (smp.wgt * interp[smp.idx]).sum(axis=1) / wsum
    sideslip = (smp.wgt * pl.qr["v"]).sum(axis=1) / wsum
    out: list[Wingstroke] = []
    for k in range(smp.a.size):
        ppd, rmsd, r2d, mmd, sed = (
            dict(zip(VARIABLES, x[k].tolist()))
            for x in (pp, fit["rms"], fit["r2"], mismatch[0], mismatch[1])
        )
        flap = flap_reason(ppd["phi"])
        reasons = ((flap,) if flap else ()) + test.reasons(ppd, mmd, rmsd, sed)
        quality = FitQuality(
            rms=rmsd,
            r2=r2d,
            mismatch=mmd,
            mismatch_se=sed,
            pp=ppd,
            n_samples=int(smp.mask[k].sum()),
            interpolated=float(interp_frac[k]),
            plane_rms=float(pl.rms[k]),
            sideslip=float(sideslip[k]),
        )
        n_k, br_k = float(smp.n[k]), float(pl.br[k])
        used = smp.idx[k][smp.mask[k]]
        out.append(
            Wingstroke(
                kinematics=Kinematics._quiet(  # _check_plausible warns once per recording
                    n_k, br_k, dict(zip(VARIABLES, coefs[k])), f"{src} #{k}"
                ),
                t0=float((fr[0] + smp.a[k]) / fps + s_star[k] / smp.n[k]),
                n=n_k,
                beta_r=br_k,
                beta_body=float(pl.bb[k]),
                quality=quality,
                kept=not reasons,
                reasons=reasons,
                index=k,
                source=src,
                frames=(int(fr[used[0]]), int(fr[used[-1]])),
            )
        )
    return out


def _frame_series(
    tracks: LandmarkTracks, sm: Mapping[str, Array], smp: _Samples, pl: _Planes
) -> dict[str, Array]:
    """:attr:`KinematicsSet.series`: the smoothed waveforms per frame, each in its
    wingstroke's plane (NaN outside wingstrokes), and the wingstroke index (-1 outside)."""
    nfr, idx, mask = tracks.n_frames, smp.idx, smp.mask
    series: dict[str, Array] = {"t": tracks.t, "chi": sm["chi"]}
    per = {
        "beta": pl.ang_sm[..., 1],
        "phi": pl.ang_sm[..., 2],
        "theta": pl.ang_sm[..., 3],
        "alpha": pl.ang_sm[..., 4],
        "u": pl.qs["u"],
        "v": pl.qs["v"],
        "w": pl.qs["w"],
    }
    for v, x in per.items():
        arr = np.full(nfr, np.nan)
        arr[idx[mask]] = x[mask]
        series[v] = arr
    ws_index = np.full(nfr, -1)
    ws_index[idx[mask]] = np.broadcast_to(np.arange(smp.a.size)[:, None], idx.shape)[mask]
    series["wingstroke"] = ws_index
    return series


#: Usual mean wing-tip speed relative to the body, ``2 phi_pp R n`` (m/s): moths from small
#: pyralids to hawkmoths flap at about 1-10 m/s. Outside it the frame rate (which scales n) or
#: the length unit is the usual cause; the frequency alone cannot tell a 10x wrong frame rate
#: (2.6 Hz is a possible wingbeat), the tip speed of a 45 mm wing at 2.6 Hz can.
TIP_SPEED_RANGE = (0.6, 60.0)


def _check_plausible(tracks: LandmarkTracks, strokes: list[Wingstroke]) -> None:
    """Warn (:class:`~mothbem.exceptions.PlausibilityWarning`, once per recording) about a
    mean wingbeat frequency, frames per wingbeat, mean flight speed u or mean wing-tip speed
    outside the usual ranges (wingstrokes of a wing that does not flap left out)."""
    src = tracks.source
    flaps = [w for w in strokes if flap_reason(w.quality.pp["phi"]) is None]
    flapping = flaps or strokes
    n = float(np.mean([w.n for w in flapping]))
    check_plausible("wingbeat frequency", n, f"{src}: mean of the wingstrokes", stacklevel=4)
    check_plausible(
        "frames per wingbeat", tracks.fps / n, f"{src}: at {tracks.fps:g} fps", stacklevel=4
    )
    u = float(np.mean([w.kinematics.mean("u") for w in flapping]))
    check_plausible("flight speed", u, f"{src}: mean u of the wingstrokes", stacklevel=4)
    if not flaps:
        return
    span = np.linalg.norm(tracks.positions["wingtip"] - tracks.positions["hinge_right"], axis=1)
    phi_pp = float(np.mean([w.quality.pp["phi"] for w in flapping]))
    tip = 2.0 * phi_pp * float(np.median(span)) * n
    lo, hi = TIP_SPEED_RANGE
    if not lo <= tip <= hi:
        warnings.warn(
            f"{src}: mean wing-tip speed 2 phi_pp R n = {tip:.3g} m/s (phi_pp "
            f"{np.degrees(phi_pp):.3g} deg, R {1e3 * float(np.median(span)):.3g} mm, n "
            f"{n:.4g} Hz) is outside the usual range ({lo:g} to {hi:g} m/s); check for a "
            f"wrong frame rate (fps={tracks.fps:g}) or length unit (unit={tracks.unit!r})",
            PlausibilityWarning,
            stacklevel=3,
        )


def _provenance(tracks: LandmarkTracks, smoothing: int, fit_smoothed: bool) -> Provenance:
    """What produced a recording's wingstrokes: the landmark file with its sha256 (if the tracks
    came from a file), fps, unit, wind, gravity, max_gap, smoothing."""
    settings: dict[str, Any] = {
        "source": tracks.source,
        "fps": tracks.fps,
        "unit": tracks.unit,
        "wind": tracks.wind,
        "gravity": tracks.gravity,
        "gravity_from": "plumb line" if tracks.plumb is not None else "given",
        "max_gap": tracks.max_gap,
        "smoothing": smoothing,
        "fit_smoothed": fit_smoothed,
    }
    if tracks.dropped:
        settings["dropped_landmarks"] = dict(tracks.dropped)
    inputs = ((tracks.source, tracks.sha256),) if tracks.sha256 else ()
    return Provenance(inputs=inputs, settings=settings)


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
        Its :attr:`~KinematicsSet.provenance` records the file (with sha256), fps, unit, wind,
        gravity, max_gap and smoothing; its ``to_csv`` starts with them as ``#`` lines.

    Warns
    -----
    PlausibilityWarning
        Once per recording, with the value and the usual range: a mean wingbeat frequency
        outside 1-1000 Hz, fewer than 10 frames per wingbeat, a mean flight speed u below 0 or
        above 10 m/s, a mean wing-tip speed outside :data:`TIP_SPEED_RANGE` (a wrong frame
        rate or length unit). Wingstrokes whose phi p-p is under 10 deg are excluded ("the
        wing does not flap").

    Raises
    ------
    InputError
        ``tracks`` not LandmarkTracks, a bad ``smoothing``, ``fit_smoothed`` or
        ``periodicity``; or, naming the file, landmark and frames: the tip coincides with the
        hinge, the trailing edge lies on the span axis, the head coincides with the thorax, the
        body axis is vertical, the file is left-handed (or the hinges swapped), too few frames,
        or the recording holds no complete wingstroke.

    Notes
    -----
    The steps and conventions are listed in the module docstring
    (:mod:`mothbem.kinematics.extract`); each step is a function of its own below.
    """
    smoothing, test = _check_arguments(tracks, smoothing, fit_smoothed, periodicity)
    _check_raw_geometry(tracks)
    hinge_l, head_l = _held_landmarks(tracks)
    raw, sm, valid = _frame_quantities(tracks, smoothing)
    smp = _samples(_find_onsets(tracks, raw, sm, valid, hinge_l, smoothing), tracks.fps)
    pl = _planes(tracks, smp, raw, sm, hinge_l)
    fit = _fit(smp, pl, fit_smoothed)
    mismatch = _mismatch(tracks, raw, smp, pl, hinge_l, test.window, fit["noise_var"])
    settings = {
        "smoothing": smoothing,
        "fit_smoothed": fit_smoothed,
        "periodicity": test,
        "hinge_l": hinge_l,
        "head_l": head_l,
        "smoothing_gain": moving_average_gain(
            float(np.mean(smp.n)) * np.arange(1, 4), smoothing, tracks.fps
        ),
    }
    strokes = _wingstrokes(tracks, smp, pl, fit, mismatch, test)
    _check_plausible(tracks, strokes)
    return KinematicsSet(
        strokes,
        name=name or tracks.source,
        series=_frame_series(tracks, sm, smp, pl),
        sources=[tracks.source],
        settings=settings,
        provenance=_provenance(tracks, smoothing, fit_smoothed),
    )


__all__ = [
    "extract_kinematics",
    # defined in mothbem.kinematics.frames_fit and .wingstrokes, importable from here too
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
    "average_kinematics",
]
