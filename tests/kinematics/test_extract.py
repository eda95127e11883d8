"""Kinematics from landmark tracks (issue 4): round trip, frames, definitions, exclusion, errors.

The round trip flies a synthetic moth (``mothbem.tracks.synthetic``: docs/model.md's rotation
matrices, forward only, no code shared with ``mothbem.kinematics.extract``) with Table S6
kinematics, writes its landmarks as an XMALab or DLTdv CSV, reads them back and extracts the
kinematics again.

Tolerances come from a noise model (:func:`noise_sigma`) whose derivation is in its docstring;
:func:`test_noise_model_predicts_the_scatter` checks it against a Monte Carlo, so the stated
``5 sigma`` are real standard errors, not tuned numbers.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mothbem.conventions import fourier
from mothbem.exceptions import InputError
from mothbem.io.landmarks import read_landmarks
from mothbem.kinematics.consistent import PerturbedKinematics, extraction_consistent, ramp
from mothbem.kinematics.extract import (
    BOUND_NAMES,
    KinematicsSet,
    PeriodicityTest,
    average_kinematics,
    body_frames,
    extract_kinematics,
    fit_stroke_plane,
    wing_angles,
)
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.tracks.synthetic import MothGeometry, synthesize_tracks
from mothbem.tracks.tracks import tracks_from_arrays

# Table S6 of the SI (Aiello, Sikandar et al. 2021, J. R. Soc. Interface; "Fourier series
# coefficients ... before the trim search"), copied by hand from the project's transcription of
# the table (the OCR's "a4" rows are a3). Columns HL (Hyles lineata, hawkmoth) and AL (Actias luna,
# silkmoth); each row [a0, a1, a2, a3, b1, b2, b3]; chi..alpha in rad, u, w in m/s.
TABLE_S6 = {
    "HL": {
        "chi": [0.5591, -0.0085, 0.0000, -0.0011, -0.0253, -0.0136, -0.0062],
        "beta": [0.4205, 0.0105, -0.0012, 0.0009, 0.0255, 0.0130, 0.0059],
        "phi": [0.3855, 0.9513, -0.0026, 0.0072, 0.0098, -0.0665, -0.0035],
        "theta": [0.0017, -0.0006, -0.0865, -0.0213, -0.0757, -0.0163, 0.0066],
        "alpha": [1.3867, 0.0927, -0.0398, 0.0188, -0.5601, -0.0825, -0.0510],
        "u": [1.5098, 0.0461, 0.0217, 0.0049, -0.0588, -0.0202, -0.0276],
        "w": [-0.3202, -0.0228, 0.0296, 0.0483, 0.2235, -0.0151, 0.0354],
    },
    "AL": {
        "chi": [0.2519, 0.1003, 0.0083, -0.0042, -0.1663, 0.0077, -0.0122],
        "beta": [1.2480, -0.1111, 0.0022, 0.0128, 0.1436, -0.0177, 0.0087],
        "phi": [0.1868, 1.0869, 0.0064, 0.0223, -0.0094, -0.1232, 0.0076],
        "theta": [0.0009, -0.0024, -0.0266, -0.0062, -0.0803, 0.0877, 0.0161],
        "alpha": [1.4245, -0.1188, 0.0187, 0.0307, -0.2561, -0.0131, -0.0492],
        "u": [2.9599, -0.0977, 0.0347, -0.0019, -0.1884, -0.0716, -0.0583],
        "w": [0.1367, 0.2926, -0.0562, 0.0024, 0.0533, 0.0360, 0.0378],
    },
}
# Wingbeat frequencies of Table S4 (Hz; the trimmed values, used only as realistic n), frame rates
# of SI section C (hawkmoths 2000 fps, silkmoths 1000 fps); beta_r of the size Table S4 reports
# (-4.4 to +5.6 deg); plausible landmark geometry for each body size (m).
SPECIES = {
    "HL": dict(n=38.968, fps=2000.0, beta_r=np.radians(-3.0), geometry=MothGeometry()),
    "AL": dict(
        n=13.289,
        fps=1000.0,
        beta_r=np.radians(5.0),
        geometry=MothGeometry(
            head=(0.012, 0.0, 0.0),
            hinge=(0.005, 0.005, -0.004),
            wing_length=0.055,
            trailing_edge=(0.03, 0.025),
        ),
    ),
}
NOISE = 2e-4  # digitising noise, m per coordinate ("a few tenths of a millimetre")
DROP = 0.03  # fraction of frames left undigitised, per landmark, single frames
TUNNEL = 0.7  # m/s, the SI's wind speed


def truth_of(code: str) -> Kinematics:
    """Table S6 kinematics made consistent with the extraction's definitions
    (:func:`mothbem.kinematics.consistent.extraction_consistent`: stroke plane fixed to the body
    and the least-squares plane, time origin at the maximum of phi)."""
    sp = SPECIES[code]
    kin = Kinematics(sp["n"], sp["beta_r"], TABLE_S6[code], name=code)
    return extraction_consistent(kin)


def noise_sigma(
    truth: Kinematics, fps: float, sigma: float, geo: MothGeometry
) -> tuple[np.ndarray, float, float]:
    """Standard errors of a wingstroke's fitted coefficients, beta_r and n for digitising noise.

    Every landmark coordinate carries independent noise ``sigma`` (m); a wingstroke has
    ``N = fps / n`` frames. Per frame, the noise of each angle is:

    * ``chi`` (and ``beta = beta_body - chi``): ``s_chi = sqrt(2) sigma / L``, L the head-COM
      distance (head and thorax noise, perpendicular to the axis). The heading of ``x_b`` is
      averaged over the wingstroke: ``s_psi = s_chi / cos(chi) / sqrt(N)``.
    * tip direction (phi): ``s_tip = sqrt(2 sigma^2 + (s_chi |h|)^2) / R``: tip and COM noise, and
      the held hinge ``h`` turning with chi; R the wing length.
    * theta additionally: the plane pitches with the frame's chi noise, ``s_chi sin(phi)``.
    * alpha: the trailing-edge point at distance c behind the span axis,
      ``(2 sigma^2 + (s_chi |h|)^2) / c^2``, the plane's pitch noise ``s_chi^2 cos^2(phi)`` and the
      span axis' own noise lever ``(s_tip r_te / c)^2``, summed.

    A least-squares Fourier fit over one period passes white per-frame noise ``s`` into each
    coefficient as ``s / sqrt(N)`` (a0) and ``s sqrt(2 / N)`` (a_k, b_k). Then:

    * phi's b1 is tied by the onset definition (phi' = 0 at t0: ``b1 = -(2 b2 + 3 b3)``), so
      ``sqrt(4 + 9)`` times a harmonic's error; phi's a0 also takes the heading error
      (``s_psi / cos(beta)``) and the roll error (``s_br sin(beta)``), since a rotation about
      ``z_b`` re-expresses in ``Rx(beta_r) Ry(-beta) Rz(phi)`` as ``d beta_r = d psi tan(beta)``,
      ``d phi = d psi / cos(beta)``.
    * the onset time t0 has error ``sqrt(14) om sigma_harm / |phi''(0)|``; moving t0 moves every
      other parameter's harmonic k by ``k om dt0`` times its amplitude.
    * beta_r: the plane fit's ``s_theta / sqrt(N <cos^2 phi cos^2 beta>)`` and the heading's
      ``s_psi tan(beta)``; beta's a0 the fit's ``s_theta / sqrt(N <sin^2 phi>)`` and chi's a0.
    * u, w are fitted to the COM displacement (noise sigma) with the integrated basis
      ``[1, t, sin(k om t)/(k om), -cos(k om t)/(k om)]``: the exact least-squares covariance
      ``sigma^2 (X^T X)^-1`` is used.
    * n: each onset is the vertex of a least-squares quartic through +-N/4 frames of phi; its
      slope error over phi'' gives the onset's time error, and ``n = 1 / (t1 - t0)`` takes
      ``sqrt(2)`` of it, times ``n^2``.

    Returns
    -------
    sigma : (7, 7) ndarray
        Rows in VARIABLES order, columns a0..a3, b1..b3 (rad, m/s).
    s_beta_r : float
        rad.
    s_n : float
        Hz.
    """
    n = truth.n
    tab = truth.as_array()
    N = fps / n
    s = np.arange(2048) / 2048
    val = {v: fourier.series(tab[i], 1.0, s) for i, v in enumerate(VARIABLES)}
    h = np.linalg.norm(geo.hinge)
    L = np.linalg.norm(geo.head)
    R = geo.wing_length
    r_te, c = geo.trailing_edge
    s_chi = np.sqrt(2) * sigma / L
    s_psi = s_chi / np.cos(np.mean(val["chi"]))
    s_tip = np.sqrt(2 * sigma**2 + (s_chi * h) ** 2) / R
    phi, be = val["phi"], val["beta"]
    cos2 = np.mean(np.cos(phi) ** 2)
    s_theta = np.sqrt(s_tip**2 + s_chi**2 * np.mean(np.sin(phi) ** 2))
    s_alpha = np.sqrt(
        (2 * sigma**2 + (s_chi * h) ** 2) / c**2 + s_chi**2 * cos2 + (s_tip * r_te / c) ** 2
    )
    out = np.zeros((7, 7))
    for i, sv in enumerate((s_chi, s_chi, s_tip, s_theta, s_alpha)):
        out[i, 0] = sv / np.sqrt(N)
        out[i, 1:] = sv * np.sqrt(2 / N)
    cb, sb = np.cos(np.mean(be)), np.sin(np.mean(be))
    s_bb = s_theta / np.sqrt(N * np.mean(np.sin(phi) ** 2))
    s_brp = s_theta / np.sqrt(N * np.mean(np.cos(phi) ** 2 * np.cos(be) ** 2))
    s_head = s_psi / np.sqrt(N)
    s_br = float(np.hypot(s_brp, s_head * sb / cb))
    out[1, 0] = np.hypot(out[1, 0], s_bb)
    out[2, 0] = np.sqrt(out[2, 0] ** 2 + (s_head / cb) ** 2 + (s_brp * sb) ** 2)
    out[2, 4] = np.sqrt(13) * out[2, 5]
    k = np.arange(1, 4)
    om = 2 * np.pi * n
    phi_dd = abs(om**2 * np.sum(k**2 * tab[2, 1:4]))
    s_phase = om * (om * out[2, 5] * np.sqrt(14) / phi_dd)
    for i in (0, 1, 3, 4, 5, 6):
        amp = np.hypot(tab[i, 1:4], tab[i, 4:7])
        out[i, 1:4] = np.hypot(out[i, 1:4], k * s_phase * amp)
        out[i, 4:7] = np.hypot(out[i, 4:7], k * s_phase * amp)
    tau = np.arange(int(N)) / fps
    omk = om * k
    x = np.column_stack(
        [
            np.ones_like(tau),
            tau,
            np.sin(np.outer(tau, omk)) / omk,
            -np.cos(np.outer(tau, omk)) / omk,
        ]
    )
    sd = sigma * np.sqrt(np.diag(np.linalg.inv(x.T @ x)))[1:]
    out[5] = np.hypot(out[5], sd)
    out[6] = np.hypot(out[6], sd)
    m = max(3, round(0.25 * N))
    v = np.vander(np.arange(-m, m + 1) / m, 5, increasing=True)
    s_slope = s_tip * np.sqrt(np.linalg.inv(v.T @ v)[1, 1]) * fps / m
    s_n = float(n**2 * np.sqrt(2) * s_slope / phi_dd)
    return out, s_br, s_n


def fly(
    code: str,
    *,
    noise: float,
    drop: float,
    seed: int,
    naming: str = "xmalab",
    tmp: Path | None = None,
    n_wingstrokes: float = 8.3,
    kin=None,
):
    """Synthetic recording of species ``code`` and its extraction (through a CSV if ``tmp``)."""
    sp = SPECIES[code]
    rec = synthesize_tracks(
        kin if kin is not None else truth_of(code),
        n_wingstrokes=n_wingstrokes,
        fps=sp["fps"],
        geometry=sp["geometry"],
        noise=noise,
        drop_fraction=drop,
        max_drop_run=1,
        tunnel_speed=TUNNEL,
        tilt=np.radians(8.0),
        yaw=0.7,
        naming=naming,
        seed=seed,
    )
    if tmp is None:
        tracks = rec.tracks()
    else:
        path = rec.to_csv(tmp / f"{code}_{seed}.csv")
        tracks = read_landmarks(path, rec.columns, fps=rec.fps, unit=rec.unit, wind=rec.wind)
    return rec, extract_kinematics(tracks)


# =================================================================================================
# Round trip
# =================================================================================================
@pytest.mark.parametrize("code,naming", [("HL", "xmalab"), ("AL", "dltdv")])
def test_round_trip_noise_free_is_exact(tmp_path: Path, code: str, naming: str) -> None:
    """No noise, no drops, tilted plumb, wind, yawed file frame: the conventions invert exactly.

    What remains is the sub-frame location of each onset (a quartic through sampled phi, whose
    vertex bias varies with the sampling phase by a few mHz), which leaves n within 0.02 Hz
    (measured <= 0.008) and every coefficient within 1e-3 rad or m/s (measured <= 3e-4).
    """
    truth = truth_of(code)
    rec, ks = fly(code, noise=0.0, drop=0.0, seed=11, naming=naming, tmp=tmp_path)
    assert len(ks.all) >= 6 and not ks.excluded
    for w in ks.wingstrokes:
        assert abs(w.n - truth.n) < 0.02
        assert abs(w.beta_r - truth.beta_r) < 1e-4
        np.testing.assert_allclose(w.as_array(), truth.as_array(), rtol=0, atol=1e-3)
    np.testing.assert_allclose(ks.mean.as_array(), truth.as_array(), rtol=0, atol=5e-4)
    # t0 is the maximum of phi: consecutive onsets one period apart, on the truth's phase grid
    t0 = np.array([w.t0 for w in ks.wingstrokes])
    np.testing.assert_allclose(np.diff(t0), 1 / truth.n, rtol=1e-3)
    first = 1 if naming == "xmalab" else 0  # XMALab numbers frames from 1
    phase = (t0 - first / rec.fps - rec.time_offset) * truth.n
    np.testing.assert_allclose(phase - np.round(phase), 0.0, atol=2e-4)


@pytest.mark.parametrize("code", ["HL", "AL"])
def test_round_trip_interpolation_error_is_below_the_noise(code: str) -> None:
    """Noise-free tracks with 3 % of each landmark's frames undigitised (single frames).

    Linear interpolation replaces a dropped frame's harmonic k by cos(k om dt) of it; the
    resulting error stays below one standard error of the 0.2 mm noise model, so the noisy
    round trip adds 1 sigma to its 5 sigma tolerance for it.
    """
    truth = truth_of(code)
    sp = SPECIES[code]
    sig, s_br, s_n = noise_sigma(truth, sp["fps"], NOISE, sp["geometry"])
    for seed in (1, 2):
        _, ks = fly(code, noise=0.0, drop=DROP, seed=seed)
        assert not ks.excluded
        for w in ks.all:
            assert np.all(np.abs(w.as_array() - truth.as_array()) <= sig)
            assert abs(w.n - truth.n) <= s_n and abs(w.beta_r - truth.beta_r) <= s_br


@pytest.mark.parametrize("code,naming", [("HL", "xmalab"), ("AL", "dltdv")])
def test_round_trip_recovers_kinematics(tmp_path: Path, code: str, naming: str) -> None:
    """The issue's round trip: 0.2 mm digitising noise, 3 % dropped frames, plumb line tilted by
    8 deg, 0.7 m/s wind, ~8 wingstrokes at the SI's frame rates, through a CSV.

    Every wingstroke's n, beta_r and 49 coefficients lie within 6 sigma of the truth
    (:func:`noise_sigma`: 5 sigma for the noise, 1 sigma for interpolation, see
    ``test_round_trip_interpolation_error_is_below_the_noise``); the mean over K wingstrokes
    within 5 sigma / sqrt(K) + 1 sigma.
    """
    truth = truth_of(code)
    sp = SPECIES[code]
    sig, s_br, s_n = noise_sigma(truth, sp["fps"], NOISE, sp["geometry"])
    rec, ks = fly(code, noise=NOISE, drop=DROP, seed=5, naming=naming, tmp=tmp_path)
    assert len(ks.all) >= 6 and not ks.excluded, [w.reasons for w in ks.excluded]
    worst = 0.0
    for w in ks.wingstrokes:
        err = np.abs(w.as_array() - truth.as_array())
        worst = max(worst, float(np.max(err / sig)))
        assert np.all(err <= 6 * sig), (w.index, np.round(err / sig, 1))
        assert abs(w.n - truth.n) <= 6 * s_n
        assert abs(w.beta_r - truth.beta_r) <= 6 * s_br
    k = len(ks.wingstrokes)
    err_mean = np.abs(ks.mean.as_array() - truth.as_array())
    assert np.all(err_mean <= (5 / np.sqrt(k) + 1) * sig)
    assert abs(ks.mean.n - truth.n) <= (5 / np.sqrt(k) + 1) * s_n
    assert worst > 0.3  # the noise did reach the fit (not trivially exact)


def test_noise_model_predicts_the_scatter() -> None:
    """Monte Carlo (10 recordings, ~70 wingstrokes of HL, 0.2 mm noise, no drops): the observed
    standard deviation of every coefficient, of n and of beta_r is at most 1.35 times
    :func:`noise_sigma` (1.1 allowed for the model, plus 3 standard errors of a 70-sample
    standard deviation); the model is deliberately conservative elsewhere."""
    truth = truth_of("HL")
    sp = SPECIES["HL"]
    sig, s_br, s_n = noise_sigma(truth, sp["fps"], NOISE, sp["geometry"])
    errs, dn, dbr = [], [], []
    for seed in range(100, 110):
        _, ks = fly("HL", noise=NOISE, drop=0.0, seed=seed)
        for w in ks.all:
            errs.append(w.as_array() - truth.as_array())
            dn.append(w.n - truth.n)
            dbr.append(w.beta_r - truth.beta_r)
    errs = np.array(errs)
    assert errs.shape[0] >= 60
    ratio = errs.std(axis=0) / sig
    assert ratio.max() <= 1.35, np.round(ratio, 2)
    assert np.std(dn) <= 1.35 * s_n and np.std(dbr) <= 1.35 * s_br
    assert np.all(np.abs(errs.mean(axis=0)) <= 4 * sig / np.sqrt(errs.shape[0]))  # unbiased


def test_smoothing_attenuates_only_when_fitting_smoothed_tracks() -> None:
    """The SI's 10-frame moving average attenuates harmonic k by its gain at k n (0.94, 0.76,
    0.52 at 39 Hz and 2000 fps); the default fits the unsmoothed tracks and is unbiased."""
    truth = truth_of("HL")
    rec = synthesize_tracks(truth, n_wingstrokes=6.3, fps=2000, seed=3)
    unb = extract_kinematics(rec.tracks())
    smo = extract_kinematics(rec.tracks(), fit_smoothed=True)
    gain = smo.settings["smoothing_gain"]
    np.testing.assert_allclose(gain, [0.9375, 0.7644, 0.5196], atol=2e-3)
    amp = lambda t, i: np.hypot(t[i, 1:4], t[i, 4:7])  # noqa: E731
    for i in (5, 6):  # u, w: linear in the positions, so exact
        np.testing.assert_allclose(
            amp(smo.mean.as_array(), i) / amp(truth.as_array(), i), gain, rtol=2e-3
        )
    assert amp(smo.mean.as_array(), 2)[0] / amp(truth.as_array(), 2)[0] == pytest.approx(
        gain[0], abs=0.01
    )  # phi's fundamental
    np.testing.assert_allclose(unb.mean.as_array(), truth.as_array(), atol=5e-4)


# =================================================================================================
# Frames and definitions
# =================================================================================================
def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=9, max_size=9))
def test_body_frames_orthonormal_right_handed(x: list[float]) -> None:
    head = np.array(x[:3]) * 0.01 + np.array([0.01, 0.002, 0.004])
    thorax = np.array(x[3:6]) * 0.001
    g = _unit(np.array(x[6:9]) * 0.4 + np.array([0.1, -0.2, -1.0]))
    xl = _unit(head - thorax)
    if abs(xl @ g) > 0.99:
        return
    fr = body_frames(head[None], thorax[None], g)
    for r in (fr.l[0], fr.b[0]):
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(fr.l[0][:, 0], xl, atol=1e-12)  # x_l to the head
    np.testing.assert_allclose(fr.b[0][:, 2], g, atol=1e-12)  # z_b down
    assert abs(fr.b[0][:, 0] @ g) < 1e-12  # x_b horizontal
    np.testing.assert_allclose(fr.l[0][:, 1], fr.b[0][:, 1], atol=1e-12)  # no body roll
    assert np.sin(fr.chi[0]) == pytest.approx(-(xl @ g), abs=1e-12)  # nose up > 0
    c, s = np.cos(fr.chi[0]), np.sin(fr.chi[0])
    ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    np.testing.assert_allclose(fr.l[0], fr.b[0] @ ry, atol=1e-12)  # v_b = Ry(chi) v_l


def test_hand_made_frame_matches_definitions() -> None:
    """A single frame built by hand from the definitions in words (not from the rotation
    matrices): file Z up, heading 40 deg from X, body 25 deg nose up, stroke plane 35 deg below
    the horizontal along the downstroke, tip 30 deg toward the start of the downstroke and
    10 deg to the +z_s side, chord at 20 deg to the stroke plane, leading edge up."""
    chi, beta, phi, theta, alpha = np.radians([25.0, 35.0, 30.0, 10.0, 20.0])
    psi = np.radians(40.0)
    g = np.array([0.0, 0.0, -1.0])
    xb = np.array([np.cos(psi), np.sin(psi), 0.0])
    zb = g
    yb = np.cross(zb, xb)  # to the right wing
    thorax = np.array([0.1, 0.2, 0.3])
    head = thorax + 0.013 * (np.cos(chi) * xb - np.sin(chi) * zb)
    fr = body_frames(head[None], thorax[None], g)
    assert fr.chi[0] == pytest.approx(chi, abs=1e-12)
    np.testing.assert_allclose(fr.b[0], np.stack([xb, yb, zb], axis=1), atol=1e-12)
    # stroke plane: x_s forward and down at beta, y_s to the right, z_s = x_s x y_s
    xs = np.cos(beta) * xb + np.sin(beta) * zb
    ys = yb
    zs = np.cross(xs, ys)
    tip_dir = (
        -np.sin(phi) * np.cos(theta) * xs + np.cos(phi) * np.cos(theta) * ys + np.sin(theta) * zs
    )
    # wing frame: y_w the span, x_w in the stroke plane along increasing -phi, z_w = x_w x y_w
    yw = tip_dir
    xw = np.cos(phi) * xs + np.sin(phi) * ys
    zw = np.cross(xw, yw)
    chord_le = np.cos(alpha) * xw - np.sin(alpha) * zw  # trailing edge -> leading edge
    hinge = thorax + np.array([0.004, -0.003, 0.002])
    tip = hinge + 0.045 * tip_dir
    te = hinge + 0.028 * yw - 0.016 * chord_le
    to_b = fr.b[0].T
    p, t, a = wing_angles(to_b @ (tip - hinge), to_b @ (te - hinge), beta, 0.0)
    assert (p, t, a) == pytest.approx((phi, theta, alpha), abs=1e-12)
    # the same with the pieces in b and beta_r != 0 via docs/model.md's R_s^b = Rx(beta_r) Ry(-beta)
    br = np.radians(4.0)
    rx = np.array([[1, 0, 0], [0, np.cos(br), -np.sin(br)], [0, np.sin(br), np.cos(br)]])
    rs = rx @ np.array(
        [[np.cos(-beta), 0, np.sin(-beta)], [0, 1, 0], [-np.sin(-beta), 0, np.cos(-beta)]]
    )
    d_s = np.array([-np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta), np.sin(theta)])
    p2, t2, _ = wing_angles(rs @ d_s, None, beta, br)
    assert (p2, t2) == pytest.approx((phi, theta), abs=1e-12)
    # signs in words: phi > 0 puts the tip back (toward -x_b for a flat stroke plane); alpha
    # small with the leading edge up (-z_b) at mid-downstroke of a flat stroke plane
    p3, _, a3 = wing_angles(np.array([-0.5, 1.0, 0.0]), np.array([-0.9, 0.3, 0.2]), 0.0, 0.0)
    assert p3 > 0 and 0 < a3 < np.pi / 2


def test_stroke_plane_fit_recovers_a_body_fixed_plane() -> None:
    """Tip on a circle in a plane that pitches with the body (beta = beta_body - chi) and is
    rolled by beta_r: the fit returns both, and the angles of a point of the path."""
    bb, br = np.radians(70.0), np.radians(-6.0)
    t = np.linspace(0, 1, 60, endpoint=False)
    chi = 0.4 + 0.2 * np.sin(2 * np.pi * t)
    phi = 0.3 + 1.1 * np.cos(2 * np.pi * t)
    d = []
    for c, p in zip(chi, phi):
        b = bb - c
        rs = np.array(
            [[1, 0, 0], [0, np.cos(br), -np.sin(br)], [0, np.sin(br), np.cos(br)]]
        ) @ np.array([[np.cos(b), 0, -np.sin(b)], [0, 1, 0], [np.sin(b), 0, np.cos(b)]])
        d.append(0.04 * rs @ np.array([-np.sin(p), np.cos(p), 0.0]))
    plane = fit_stroke_plane(np.array(d), chi)
    assert plane.beta_body == pytest.approx(bb, abs=1e-10)
    assert plane.beta_r == pytest.approx(br, abs=1e-10)
    assert plane.rms < 1e-12
    p, th, _ = wing_angles(np.array(d), None, plane.beta(chi), plane.beta_r)
    np.testing.assert_allclose(p, phi, atol=1e-10)
    np.testing.assert_allclose(th, 0.0, atol=1e-10)


# =================================================================================================
# Periodicity, results, averaging
# =================================================================================================
def test_non_periodic_wingstroke_excluded_and_reported(tmp_path: Path) -> None:
    """The moth speeds up by 0.6 m/s during the 4th wingstroke: that wingstroke (and the next,
    into which the ramp reaches) is excluded, the reason names u, and the mean omits it."""
    truth = truth_of("HL")
    period = 1 / truth.n
    kin = PerturbedKinematics(truth, {"u": ramp(3.2 * period, 4.2 * period, 0.6)})
    rec = synthesize_tracks(kin, n_wingstrokes=8.3, fps=2000, noise=NOISE, seed=3, phase=0.0)
    ks = extract_kinematics(rec.tracks())
    assert len(ks.excluded) >= 1
    bad = ks.excluded[0]
    start = (bad.t0 - rec.time_offset) / period
    assert 2.9 < start < 3.3  # the wingstroke holding the ramp
    assert any(r.startswith("u ends +") and "standard errors" in r for r in bad.reasons)
    assert bad in ks.all and bad not in ks.wingstrokes and not bad.kept
    np.testing.assert_allclose(
        ks.mean.as_array(), np.mean([w.as_array() for w in ks.wingstrokes], axis=0)
    )
    rows = [r for r in ks.table if r["wingstroke"] == bad.index]
    assert len(rows) == 7 and not rows[0]["kept"] and "u ends" in rows[0]["reason"]
    assert "excluded" in repr(ks) and "excluded: u ends" in repr(bad)
    lenient = extract_kinematics(rec.tracks(), periodicity=PeriodicityTest(max_mismatch=10.0))
    assert not lenient.excluded
    with pytest.raises(ValueError, match="max_mismatch"):
        PeriodicityTest(max_mismatch=0)
    with pytest.raises(ValueError, match="unknown parameter"):
        PeriodicityTest(floors={"psi": 0.1})


def test_bounds_table_and_csv(tmp_path: Path) -> None:
    _, ks = fly("HL", noise=NOISE, drop=DROP, seed=8)
    b = ks.bounds
    assert tuple(b) == BOUND_NAMES
    for name, (lo, hi) in b.items():
        assert lo <= hi, name
    ns = [w.n for w in ks.wingstrokes]
    assert b["n"] == (min(ns), max(ns))
    pps = [w.kinematics.pp("phi") for w in ks.wingstrokes]
    assert b["phi_pp"] == pytest.approx((min(pps), max(pps)), abs=1e-9)  # batch p-p = Brent
    assert b["alpha_mean"][0] == min(w.kinematics.mean("alpha") for w in ks.wingstrokes)
    tab = ks.table
    assert len(tab) == 7 * len(ks.all) and tab.columns[0] == "source"
    assert {r["variable"] for r in tab} == set(VARIABLES)
    row = next(r for r in tab if r["variable"] == "alpha" and r["wingstroke"] == 1)
    w1 = ks.all[1]
    assert row["b1"] == w1.coeffs["alpha"][4] and row["n_Hz"] == w1.n and row["unit"] == "rad"
    path = ks.to_csv(tmp_path / "out" / "wingstrokes.csv")
    assert sorted(p.name for p in path.parent.iterdir()) == ["wingstrokes.csv"]  # no temp left
    with path.open() as fh:
        back = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    assert len(back) == len(tab) and float(back[0]["a0"]) == tab[0]["a0"]
    assert "rows" in repr(tab) and "Wingstroke(" in repr(ks.all[0])
    assert "FitQuality(" in repr(ks.all[0].quality)


def test_average_over_individuals() -> None:
    """Pooling two individuals: every kept wingstroke counts once (the SI's average)."""
    _, a = fly("HL", noise=NOISE, drop=0.0, seed=21)
    _, b = fly(
        "HL", noise=NOISE, drop=0.0, seed=22, kin=truth_of("HL").replace(n=40.5), n_wingstrokes=5.3
    )
    sp = average_kinematics([a, b], name="HL")
    assert isinstance(sp, KinematicsSet) and len(sp.all) == len(a.all) + len(b.all)
    kept = a.wingstrokes + b.wingstrokes
    np.testing.assert_allclose(sp.mean.as_array(), np.mean([w.as_array() for w in kept], axis=0))
    assert sp.mean.n == pytest.approx(np.mean([w.n for w in kept]))
    assert sp.bounds["n"][0] < 39.2 and sp.bounds["n"][1] > 40.3
    assert repr(sp).startswith("KinematicsSet('HL'") and sp.series is None
    with pytest.raises(ValueError, match="non-empty"):
        average_kinematics([])


def test_average_weighted_by_individual() -> None:
    """weight='individual': each input set (individual) counts once, whatever its length."""
    _, a = fly("HL", noise=0.0, drop=0.0, seed=31)
    _, b = fly(
        "HL", noise=0.0, drop=0.0, seed=32, kin=truth_of("HL").replace(n=41.0), n_wingstrokes=4.3
    )
    assert len(a.wingstrokes) != len(b.wingstrokes)
    sp = average_kinematics([a, b], weight="individual")
    assert sp.mean.n == pytest.approx(0.5 * (a.mean.n + b.mean.n))
    np.testing.assert_allclose(sp.mean.as_array(), 0.5 * (a.mean.as_array() + b.mean.as_array()))
    with pytest.raises(ValueError, match="weight"):
        average_kinematics([a], weight="moth")


def test_no_kept_wingstroke_is_an_error_not_a_mean() -> None:
    _, ks = fly("HL", noise=0.0, drop=0.0, seed=1, n_wingstrokes=3.3)
    strict = KinematicsSet(
        [type(w)(**{**w.__dict__, "kept": False, "reasons": ("test",)}) for w in ks.all],
        name="strict",
    )
    with pytest.raises(InputError, match="strict: no wingstroke passed the periodicity test"):
        _ = strict.mean
    with pytest.raises(InputError, match="no wingstroke passed"):
        _ = strict.bounds
    assert len(strict.table) == 7 * len(ks.all)


def test_series_and_wingstroke_attributes() -> None:
    rec, ks = fly("HL", noise=NOISE, drop=DROP, seed=9)
    s = ks.series
    assert set(s) >= {"t", "chi", "beta", "phi", "theta", "alpha", "u", "v", "w", "wingstroke"}
    inside = s["wingstroke"] >= 0
    assert np.isfinite(s["phi"][inside]).all() and np.isnan(s["phi"][~inside]).all()
    assert np.nanmax(s["phi"]) == pytest.approx(truth_of("HL").mean("phi") + 0.95, abs=0.1)
    t0 = [w.t0 for w in ks.all]
    assert all(b > a for a, b in zip(t0, t0[1:]))
    for w in ks.all:
        assert abs(w.t0 * rec.fps - w.frames[0]) <= 1.5  # onset within the first frames
        assert w.quality.n_samples in (51, 52, 53)
        assert isinstance(w.kinematics, Kinematics)
        assert w.beta_body == pytest.approx(w.kinematics.mean("beta") + w.kinematics.mean("chi"))


# =================================================================================================
# Bad input
# =================================================================================================
def _arrays_tracks(rec, source="moth3.csv", **changes):
    arrays = {k: v.copy() for k, v in rec.landmarks.items()}
    for name, (rows, value) in changes.items():
        arrays[name][rows] = value if not callable(value) else value(arrays)
    return tracks_from_arrays(
        arrays, rec.columns, fps=rec.fps, unit=rec.unit, wind=rec.wind, source=source
    )


def test_hinge_coinciding_with_tip_named() -> None:
    rec = synthesize_tracks(truth_of("HL"), n_wingstrokes=4, fps=2000, seed=1)
    hinge = rec.landmarks["hinge_R"]
    tr = _arrays_tracks(rec, wingtip_R=(slice(30, 33), lambda a: a["hinge_R"][30:33]))
    assert np.allclose(tr.positions["wingtip"][30], hinge[30] * 1e-3)
    with pytest.raises(
        ValueError,
        match=r"moth3\.csv: wing tip 'wingtip_R' coincides with the "
        r"hinge 'hinge_R'.*frame\(s\) 30, 31, 32",
    ):
        extract_kinematics(tr)


def test_too_short_for_a_wingstroke_named() -> None:
    rec = synthesize_tracks(truth_of("HL"), n_wingstrokes=0.9, fps=2000, seed=1)
    tr = rec.tracks()
    with pytest.raises(
        ValueError,
        match=r"<synthetic>: frames 0-\d+ .* hold no complete "
        r"wingstroke.*'wingtip_R'",
    ):
        extract_kinematics(tr)
    short = synthesize_tracks(truth_of("HL"), duration=0.004, fps=2000, seed=1)
    with pytest.raises(ValueError, match="too few"):
        extract_kinematics(short.tracks())


def test_left_handed_file_or_swapped_hinges_named() -> None:
    rec = synthesize_tracks(truth_of("HL"), n_wingstrokes=3, fps=2000, seed=1)
    swapped = dict(rec.columns, hinge_left="hinge_R", hinge_right="hinge_L")
    tr = tracks_from_arrays(
        rec.landmarks, swapped, fps=rec.fps, unit=rec.unit, wind=rec.wind, source="swap.csv"
    )
    with pytest.raises(
        ValueError,
        match=r"swap\.csv: the right hinge 'hinge_L' is not to the "
        r"right.*left-handed or the hinges are swapped",
    ):
        extract_kinematics(tr)


def test_degenerate_body_and_trailing_edge_named() -> None:
    rec = synthesize_tracks(truth_of("HL"), n_wingstrokes=3, fps=2000, seed=1)
    tr = _arrays_tracks(rec, head=(slice(10, 12), lambda a: a["thorax_abdomen"][10:12]))
    with pytest.raises(
        ValueError,
        match=r"moth3\.csv: head 'head' coincides with the thorax "
        r"'thorax_abdomen' in frame\(s\) 10, 11",
    ):
        extract_kinematics(tr)
    mid = lambda a: 0.5 * (a["hinge_R"][20:22] + a["wingtip_R"][20:22])  # noqa: E731
    # the trailing edge on the hinge-tip line (with the hinge held, not exactly: use all frames)
    arrays = {k: v.copy() for k, v in rec.landmarks.items()}
    arrays["trailing_edge_R"] = 0.5 * (arrays["hinge_R"] + arrays["wingtip_R"])
    tr2 = tracks_from_arrays(
        arrays, rec.columns, fps=rec.fps, unit=rec.unit, wind=rec.wind, source="te.csv"
    )
    assert mid(arrays).shape == (2, 3)
    with pytest.raises(
        ValueError,
        match=r"te\.csv: the trailing-edge point 'trailing_edge_R' "
        r"lies on the span axis",
    ):
        extract_kinematics(tr2)


def test_argument_checks() -> None:
    rec = synthesize_tracks(truth_of("HL"), n_wingstrokes=3, fps=2000, seed=1)
    with pytest.raises(ValueError, match="LandmarkTracks"):
        extract_kinematics(rec.landmarks)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="smoothing"):
        extract_kinematics(rec.tracks(), smoothing=0)
    with pytest.raises(ValueError, match="periodicity"):
        extract_kinematics(rec.tracks(), periodicity="strict")  # type: ignore[arg-type]


def test_split_modules_keep_every_name() -> None:
    """extract.py was split into frames_fit, wingstrokes and the pipeline: every public name is
    still importable from mothbem.kinematics and from mothbem.kinematics.extract, as the same
    object, and the top level's are those."""
    import mothbem
    import mothbem.kinematics as kin
    import mothbem.kinematics.extract as ext
    from mothbem.kinematics import frames_fit, wingstrokes

    for nm in ext.__all__:
        assert getattr(kin, nm) is getattr(ext, nm), nm
    for mod in (frames_fit, wingstrokes):
        for nm in mod.__all__:
            assert nm.isupper() or getattr(mod, nm).__module__ == mod.__name__, nm
    for nm in ("average_kinematics", "extract_kinematics"):  # the top level's (curated)
        assert getattr(mothbem, nm) is getattr(ext, nm)
    assert kin.KinematicsSet is ext.KinematicsSet
