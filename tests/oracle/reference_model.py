"""Independent, slow, plain-numpy test oracle for the mothbem blade-element model.

This module re-implements the quasi-steady blade-element model of ``docs/model.md`` (sections 1-8)
from the model text alone, without reference to the library's Rust kernel or its Python
wrapper. It is written for transparency, not speed:

* an explicit loop over the time samples;
* rotation matrices built explicitly, their first and second time derivatives obtained by the
  product rule from the analytic derivatives of the elementary rotations (not from the
  closed-form angular-velocity formula of ``docs/model.md``);
* the wing angular velocity ``Omega`` read off the skew matrix ``R^T dR/dt``;
* every strip force computed in the wing frame exactly as ``docs/model.md`` section 4 writes it
  (``q = (Vhat.n)((Vhat x n) x Vhat)`` with cross products, ``arccos`` for ``alpha_e``, ...),
  then rotated to the body frame strip by strip;
* moments taken per strip with the full lever arm ``(l1 + r yw + d b) x dF`` in the body frame;
* the left wing obtained by explicitly reflecting every strip force and moment with
  ``P = diag(1, -1, 1)`` (``F_left = P F_right``, ``M_left = -P M_right``).

A second, independent single-wing evaluator that works entirely in the body frame
(:func:`single_wing_body_frame`) and can build the left wing explicitly as the reflection of the
right one is included for the oracle's self-checks.

Only numpy is used. Run ``python reference_model.py`` for a quick self-check.

Choices where ``docs/model.md`` is silent (documented here so they can be compared)
------------------------------------------------------------------------------
* Spanwise-flow switch, ``"removed"``: the ``y_w`` component of ``V`` is dropped for the
  aerodynamic forces (translational force, including ``|V|`` and ``alpha_e``, and the ``|V|``
  of the rotational force). The power estimates of section 7 (``V_bar`` of ``Re`` = mean
  ``|V|`` at ``r = r2``; ``V_r = V + V_ind g_hat`` of the profile power) use the complete
  airflow ``V`` of [2] by default (``power_airflow="full"``); ``power_airflow="model"`` makes
  them use the reduced ``V`` as well (``V_ind g_hat`` then still added in full). The
  diagnostics ``speed_r2`` and ``alpha_e_r2`` follow the power airflow.
* ``V_bar`` in ``Re`` is the sample mean of ``|A + B r2|`` (``V`` evaluated exactly at
  ``r = r2``, not interpolated from strips).
* Zero guards: a strip with ``|V| == 0`` gets no translational or rotational force; a strip with
  ``|q| <= 1e-300`` gets no lift (these never trigger in the randomized tests).
* ``alpha_e``: ``arccos`` of ``-b.Vhat`` clipped to ``[-1, 1]``.
* Pitch rate ``"exact"``: ``alpha_h' = (d b_b/dt) . n_b`` and ``alpha_h'' = d/dt`` of that,
  used both in the rotational force and in both added-mass pitch terms (``phi' alpha_h' cos
  alpha`` and the ``alpha_h''`` term). ``phi''`` is left as is.
* Undefined induced speed (``phi_pp == 0`` or ``cos(beta_bar) <= 0``): ``V_ind0``, ``V_ind``,
  ``profile_power`` (series), ``P_profile``, ``P_induced`` and ``P_total`` are NaN; ``Re`` and
  parasite power are still reported.
* Parasite: per sample ``|V_b| = sqrt(u^2 + w^2)``; ``chi_e = chi + atan2(w, u)`` with the SI's
  single reflection; zero where ``|V_b| == 0``; then the plain sample mean.
"""

from __future__ import annotations

import numpy as np

NAMES = ("chi", "beta", "phi", "theta", "alpha", "u", "w")
P_MIRROR = np.diag([1.0, -1.0, 1.0])
YHAT = np.array([0.0, 1.0, 0.0])
ZHAT = np.array([0.0, 0.0, 1.0])


# ---------------------------------------------------------------------------------------------
# Fourier series
# ---------------------------------------------------------------------------------------------


def fourier_eval(coeffs, n, t):
    """Evaluate a third-order Fourier series and its first two time derivatives.

    Parameters
    ----------
    coeffs : sequence of 7 floats
        ``[a0, a1, a2, a3, b1, b2, b3]``.
    n : float
        Wingbeat frequency (Hz).
    t : array_like
        Times (s).

    Returns
    -------
    x, dx, ddx : ndarray
        ``x(t) = a0 + sum_k a_k cos(2 pi k n t) + b_k sin(2 pi k n t)`` and its derivatives.
    """
    a = [float(v) for v in coeffs]
    if len(a) != 7:
        raise ValueError("a Fourier series has 7 coefficients")
    t = np.asarray(t, dtype=float)
    x = np.full(t.shape, a[0])
    dx = np.zeros(t.shape)
    ddx = np.zeros(t.shape)
    for k in (1, 2, 3):
        ak, bk = a[k], a[3 + k]
        om = 2.0 * np.pi * k * n
        cs = np.cos(om * t)
        sn = np.sin(om * t)
        x = x + ak * cs + bk * sn
        dx = dx + om * (-ak * sn + bk * cs)
        ddx = ddx - om * om * (ak * cs + bk * sn)
    return x, dx, ddx


def fourier_times(n, N):
    """Sample times ``t_i = i / (n N)``, ``i = 0..N-1`` (s)."""
    return np.arange(N, dtype=float) / (float(n) * N)


def fourier_states(coeffs, n, N):
    """Build the sampled states of one period from Fourier coefficients.

    Parameters
    ----------
    coeffs : dict
        ``name -> [a0, a1, a2, a3, b1, b2, b3]`` for ``"chi", "beta", "phi", "theta", "alpha",
        "u", "w"``.
    n : float
        Wingbeat frequency (Hz).
    N : int
        Number of equally spaced samples per period.

    Returns
    -------
    dict
        ``name -> (x, dx, ddx)``, each an (N,) array, at ``t_i = i / (n N)``.
    """
    t = fourier_times(n, N)
    return {name: fourier_eval(coeffs[name], n, t) for name in NAMES}


# ---------------------------------------------------------------------------------------------
# Rotation matrices and their analytic derivatives with respect to the angle
# ---------------------------------------------------------------------------------------------


def Rx(a):
    """Active rotation about x by ``a`` (rad)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def Ry(a):
    """Active rotation about y by ``a`` (rad)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def Rz(a):
    """Active rotation about z by ``a`` (rad)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def dRx(a):
    """``d Rx / da``."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[0.0, 0.0, 0.0], [0.0, -s, -c], [0.0, c, -s]])


def dRy(a):
    """``d Ry / da``."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[-s, 0.0, c], [0.0, 0.0, 0.0], [-c, 0.0, -s]])


def dRz(a):
    """``d Rz / da``."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 0.0]])


def ddRx(a):
    """``d^2 Rx / da^2``."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[0.0, 0.0, 0.0], [0.0, -c, s], [0.0, -s, -c]])


def ddRy(a):
    """``d^2 Ry / da^2``."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[-c, 0.0, -s], [0.0, 0.0, 0.0], [s, 0.0, -c]])


def ddRz(a):
    """``d^2 Rz / da^2``."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[-c, s, 0.0], [-s, -c, 0.0], [0.0, 0.0, 0.0]])


def _elementary_with_time_derivs(R, dR, ddR, ang, dang, ddang):
    """Matrix ``R(ang(t))`` and its first and second time derivatives (chain rule)."""
    M = R(ang)
    dM = dR(ang) * dang
    ddM = ddR(ang) * dang * dang + dR(ang) * ddang
    return M, dM, ddM


def wing_rotation(beta_r, beta, phi, theta):
    """``R_w^b = Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta)`` and its first two time derivatives.

    Parameters
    ----------
    beta_r : float
        Stroke-plane roll (rad), constant.
    beta, phi, theta : tuple of 3 floats
        (value, first, second time derivative) of each angle.

    Returns
    -------
    R, dR, ddR : (3, 3) ndarrays
        Derived by the product rule from the elementary rotations.
    """
    A = Rx(beta_r)
    B, dB, ddB = _elementary_with_time_derivs(Ry, dRy, ddRy, -beta[0], -beta[1], -beta[2])
    C, dC, ddC = _elementary_with_time_derivs(Rz, dRz, ddRz, phi[0], phi[1], phi[2])
    D, dD, ddD = _elementary_with_time_derivs(Rx, dRx, ddRx, theta[0], theta[1], theta[2])
    R = A @ B @ C @ D
    dR = A @ (dB @ C @ D + B @ dC @ D + B @ C @ dD)
    ddR = A @ (
        ddB @ C @ D
        + B @ ddC @ D
        + B @ C @ ddD
        + 2.0 * dB @ dC @ D
        + 2.0 * dB @ C @ dD
        + 2.0 * B @ dC @ dD
    )
    return R, dR, ddR


def vee(S):
    """Vector of a (nearly) skew-symmetric matrix: ``S v = w x v`` -> ``w``."""
    return np.array(
        [0.5 * (S[2, 1] - S[1, 2]), 0.5 * (S[0, 2] - S[2, 0]), 0.5 * (S[1, 0] - S[0, 1])]
    )


# ---------------------------------------------------------------------------------------------
# Chord and normal unit vectors in the wing frame, and their alpha derivatives
# ---------------------------------------------------------------------------------------------


def chord_vec(a):
    """``b = (cos a, 0, -sin a)``, trailing to leading edge, and its first two alpha-derivatives."""
    c, s = np.cos(a), np.sin(a)
    return (np.array([c, 0.0, -s]), np.array([-s, 0.0, -c]), np.array([-c, 0.0, s]))


def normal_vec(a):
    """Dorsal normal ``n = (-sin a, 0, -cos a)`` and its first two alpha-derivatives."""
    c, s = np.cos(a), np.sin(a)
    return (np.array([-s, 0.0, -c]), np.array([-c, 0.0, s]), np.array([s, 0.0, c]))


def pitch_rates(option, beta_r, st):
    """Pitching rate ``alpha_h'`` and its time derivative ``alpha_h''`` at one sample.

    Parameters
    ----------
    option : {"planar", "exact"}
        ``"planar"``: ``alpha' - beta'``. ``"exact"``: ``(d b_b/dt) . n_b`` with ``b_b = R_w^b b``
        and ``n_b = R_w^b n``, differentiated with the matrices.
    beta_r : float
    st : dict
        name -> (value, first, second derivative) at this sample.
    """
    al, dal, ddal = st["alpha"]
    if option == "planar":
        return dal - st["beta"][1], ddal - st["beta"][2]
    if option != "exact":
        raise ValueError(f"unknown pitch_rate option {option!r}")
    R, dR, ddR = wing_rotation(beta_r, st["beta"], st["phi"], st["theta"])
    b, b_a, b_aa = chord_vec(al)
    nv, n_a, n_aa = normal_vec(al)
    db = dR @ b + R @ b_a * dal
    ddb = ddR @ b + 2.0 * (dR @ b_a) * dal + R @ (b_aa * dal * dal + b_a * ddal)
    nb = R @ nv
    dn = dR @ nv + R @ n_a * dal
    rate = float(db @ nb)
    drate = float(ddb @ nb + db @ dn)
    return rate, drate


# ---------------------------------------------------------------------------------------------
# Aerodynamic coefficients
# ---------------------------------------------------------------------------------------------


def lift_coefficient(ar, k_L=1.0):
    """``C_L = k_L (1.552 sin a cos a + 1.725 sin^2 a cos a)``."""
    return k_L * (1.552 * np.sin(ar) * np.cos(ar) + 1.725 * np.sin(ar) ** 2 * np.cos(ar))


def drag_coefficient(ar, k_D=1.0):
    """``C_D = k_D (0.0596 sin a cos a + 3.598 sin^3 a)``."""
    return k_D * (0.0596 * np.sin(ar) * np.cos(ar) + 3.598 * np.sin(ar) ** 3)


def _unit_rows(V):
    """Row norms and unit rows (zero rows stay zero)."""
    speed = np.sqrt(np.sum(V * V, axis=1))
    Vhat = np.zeros_like(V)
    ok = speed > 0.0
    Vhat[ok] = V[ok] / speed[ok, None]
    return speed, Vhat, ok


def strip_translational(V, b, n, c, dr, rho, k_L, k_D):
    """Translational force on each strip, in whatever frame ``V``, ``b`` and ``n`` are given.

    ``dF = 1/2 rho |V|^2 c dr (C_L Lhat + C_D Vhat)``, ``Lhat = q/|q|``,
    ``q = (Vhat.n)((Vhat x n) x Vhat)``, ``cos alpha_e = -b.Vhat``.

    Parameters
    ----------
    V : (ns, 3)
    b, n : (3,) or (ns, 3)
    c, dr : (ns,)
    """
    ns = V.shape[0]
    b = np.broadcast_to(b, (ns, 3))
    n = np.broadcast_to(n, (ns, 3))
    speed, Vhat, ok = _unit_rows(V)
    cos_ae = np.clip(-np.sum(b * Vhat, axis=1), -1.0, 1.0)
    alpha_e = np.arccos(cos_ae)
    alpha_r = np.where(alpha_e <= np.pi / 2.0, alpha_e, np.pi - alpha_e)
    CL = lift_coefficient(alpha_r, k_L)
    CD = drag_coefficient(alpha_r, k_D)
    Vn = np.sum(Vhat * n, axis=1)
    q = Vn[:, None] * np.cross(np.cross(Vhat, n), Vhat)
    qn = np.sqrt(np.sum(q * q, axis=1))
    Lhat = np.zeros_like(q)
    okq = qn > 1e-300
    Lhat[okq] = q[okq] / qn[okq, None]
    dF = (0.5 * rho * speed**2 * c * dr)[:, None] * (CL[:, None] * Lhat + CD[:, None] * Vhat)
    dF[~ok] = 0.0
    return dF, alpha_e


def strip_rotational(V, n, c, e, dr, rho, ahd):
    """Rotational force ``rho pi (0.75 c - e) c |V| alpha_h' dr n`` on each strip."""
    ns = V.shape[0]
    n = np.broadcast_to(n, (ns, 3))
    speed = np.sqrt(np.sum(V * V, axis=1))
    CRc2 = np.pi * (0.75 * c - e) * c
    return (rho * CRc2 * speed * ahd * dr)[:, None] * n


def strip_added_mass(n, r, c, e, dr, rho, al, dphi, ddphi, ahd, ahdd, option):
    """Added-mass force on each strip (direction ``-n``).

    ``potential_flow``: ``(pi rho/4)((phi'' sin a + phi' ah' cos a) r c^2 + h ah'' c^2) dr (-n)``;
    ``as_printed``: the last term is ``ah'' c^3 / 4`` instead.
    """
    ns = r.shape[0]
    n = np.broadcast_to(n, (ns, 3))
    h = e - c / 2.0
    sweep = (ddphi * np.sin(al) + dphi * ahd * np.cos(al)) * r * c**2
    if option == "potential_flow":
        pitch = h * ahdd * c**2
    elif option == "as_printed":
        pitch = ahdd * c**3 / 4.0
    else:
        raise ValueError(f"unknown added_mass option {option!r}")
    coef = (np.pi * rho / 4.0) * (sweep + pitch) * dr
    return coef[:, None] * (-n)


# ---------------------------------------------------------------------------------------------
# Main oracle
# ---------------------------------------------------------------------------------------------


def _sample(states, i):
    return {
        k: (float(states[k][0][i]), float(states[k][1][i]), float(states[k][2][i])) for k in NAMES
    }


def _check_states(states):
    Ns = set()
    for k in NAMES:
        if k not in states:
            raise KeyError(f"states lacks {k!r}")
        x = states[k]
        if len(x) != 3:
            raise ValueError(f"states[{k!r}] must be (value, first, second derivative)")
        for arr in x:
            Ns.add(np.asarray(arr).shape)
    if len(Ns) != 1:
        raise ValueError("all state arrays must share one shape (N,)")
    return int(next(iter(Ns))[0])


def exact_peak_to_peak(coeffs, n, grid=2**18):
    """``max - min`` of a Fourier series over one period, by brute force on a fine grid with a
    parabolic refinement at the extreme grid points (error ~ (2 pi / grid)^4 of the amplitude):
    independent of the library's Newton refinement."""
    a = np.asarray(coeffs, dtype=float)
    t = np.arange(grid) / (n * grid)
    x = fourier_eval(a, n, t)[0]
    out = []
    for sign in (1.0, -1.0):
        i = int(np.argmax(sign * x))
        y0, y1, y2 = (sign * x[(i - 1) % grid], sign * x[i], sign * x[(i + 1) % grid])
        den = y0 - 2 * y1 + y2
        out.append(sign * (y1 - (y2 - y0) ** 2 / (8 * den) if den < 0 else y1))
    return out[0] - out[1]


def reference_evaluate(
    r,
    c,
    e,
    dr,
    *,
    mass,
    wing_mass,
    body_length,
    hinge_xz,
    states,
    period,
    beta_r,
    k_L=1.0,
    k_D=1.0,
    rho=1.184,
    mu=1.849e-5,
    g=9.81,
    rho_body=1000.0,
    k_induced=1.2,
    added_mass="potential_flow",
    pitch_rate="planar",
    spanwise_flow="kept",
    power_airflow="full",
    phi_pp=None,
):
    """Evaluate the blade-element model over one sampled wingstroke, slowly and plainly.

    Parameters
    ----------
    r, c, e, dr : (ns,) array_like
        Strip centre radius, chord, leading-edge-to-axis distance and strip width (m).
    mass, wing_mass : float
        Total mass ``m_t`` and one combined wing's mass ``m_w`` (kg).
    body_length : float
        ``l_b`` (m).
    hinge_xz : (2,) array_like
        Hinge position ``(x, z)`` in the body-long frame (m).
    states : dict
        name -> (x, dx, ddx), (N,) arrays at N equally spaced phases of one period.
    period : float
        Wingstroke period (s). Only used for the returned time vector.
    beta_r : float
        Stroke-plane roll (rad).
    k_L, k_D : float
        Trim factors on the lift and drag coefficients.
    rho, mu, g, rho_body, k_induced : float
        Air density, air viscosity, gravity, body density, induced-power factor.
    added_mass : {"potential_flow", "as_printed"}
    pitch_rate : {"planar", "exact"}
    spanwise_flow : {"kept", "removed"}
        Whether the aerodynamic forces see the spanwise (``y_w``) component of ``V``.
    power_airflow : {"full", "model"}
        Which airflow the power estimates (``V_bar`` in ``Re``, ``V_r`` of the profile power)
        use when ``spanwise_flow="removed"``: ``"full"`` (default) the complete relative
        airflow ``V`` of [2], so the spanwise switch changes only the aerodynamic forces;
        ``"model"`` the force model's airflow without its ``y_w`` component. Irrelevant
        when the spanwise flow is kept.

    Returns
    -------
    dict
        Both wings, body-attached frame (x forward, z down). Time series: ``"t"``, ``"force"``,
        ``"force_translational"``, ``"force_rotational"``, ``"force_added_mass"``, ``"moment"``,
        ``"moment_translational"``, ``"moment_rotational"``, ``"moment_added_mass"``,
        ``"inertial_force"`` (N, 3); ``"inertial_power"``, ``"profile_power"``,
        ``"parasite_power"`` (N,). Scalars: ``"P_profile"``, ``"P_induced"``, ``"P_parasite"``,
        ``"P_total"``, ``"V_ind"``, ``"V_ind0"``, ``"Re"``, ``"mean_abs_inertial_power"``,
        ``"CD_pro"`` and ``"F_up"`` (wingstroke-mean upward profile-drag force, both wings), and
        morphology ``"S"``, ``"R"``, ``"r2"``, ``"c_bar"``, ``"phi_pp"``. Diagnostics (N,):
        ``"speed_r2"`` and ``"alpha_e_r2"`` (``|V|`` and ``alpha_e`` at ``r = r2``, with the
        spanwise switch applied), ``"chi_e"`` (body angle of attack after the reflection; at
        zero body speed ``chi + atan2(0, 0) = chi``), ``"body_speed"`` (``sqrt(u^2 + w^2)``).
    """
    if spanwise_flow not in ("kept", "removed"):
        raise ValueError(f"unknown spanwise_flow option {spanwise_flow!r}")
    if pitch_rate not in ("planar", "exact"):
        raise ValueError(f"unknown pitch_rate option {pitch_rate!r}")
    if added_mass not in ("potential_flow", "as_printed"):
        raise ValueError(f"unknown added_mass option {added_mass!r}")
    if power_airflow not in ("full", "model"):
        raise ValueError(f"unknown power_airflow option {power_airflow!r}")
    r = np.asarray(r, dtype=float)
    c = np.asarray(c, dtype=float)
    e = np.asarray(e, dtype=float)
    dr = np.broadcast_to(np.asarray(dr, dtype=float), r.shape).astype(float)
    ns = r.shape[0]
    N = _check_states(states)
    d = e - c / 4.0
    h = e - c / 2.0

    # morphology
    S = float(np.sum(c * dr))
    R_span = float(r[-1] + dr[-1] / 2.0)
    c_bar = S / R_span
    r2 = float(np.sqrt(np.sum(c * r**2 * dr) / S))
    m_b = mass - 2.0 * wing_mass
    w_body = np.sqrt(6.0 * m_b / (np.pi * body_length * rho_body))
    sigma = wing_mass / S  # wing mass per unit area
    l1_l = np.array([float(hinge_xz[0]), 0.0, float(hinge_xz[1])])

    out = {
        k: np.zeros((N, 3))
        for k in (
            "force_translational",
            "force_rotational",
            "force_added_mass",
            "moment_translational",
            "moment_rotational",
            "moment_added_mass",
            "inertial_force",
        )
    }
    inertial_power = np.zeros(N)
    # kept for the power pass
    V_store = np.zeros((N, ns, 3))
    Vr2_speed = np.zeros(N)
    alpha_e_r2 = np.zeros(N)
    R_store = np.zeros((N, 3, 3))

    rvec = r[:, None] * YHAT[None, :]  # r yhat in w, (ns, 3)

    for i in range(N):
        st = _sample(states, i)
        chi, dchi, _ = st["chi"]
        al, dal, ddal = st["alpha"]
        phi, dphi, ddphi = st["phi"]
        u = st["u"][0]
        w = st["w"][0]

        R, dR, ddR = wing_rotation(beta_r, st["beta"], st["phi"], st["theta"])
        R_store[i] = R
        Omega = vee(R.T @ dR)  # wing angular velocity, in w

        l1_b = Ry(chi) @ l1_l
        omega_b = np.array([0.0, dchi, 0.0])
        Vb_w = R.T @ np.array([u, 0.0, w])
        hinge_w = R.T @ np.cross(omega_b, l1_b)

        # relative airflow at each strip's point on the pitching axis, wing frame
        V = -(Vb_w[None, :] + hinge_w[None, :] + np.cross(Omega[None, :], rvec))
        # same at r = r2, for the Reynolds number
        Vr2 = -(Vb_w + hinge_w + np.cross(Omega, r2 * YHAT))
        if spanwise_flow == "removed":
            V_force = V.copy()
            V_force[:, 1] = 0.0
        else:
            V_force = V
        if spanwise_flow == "removed" and power_airflow == "model":
            V_store[i] = V_force
            Vr2[1] = 0.0
        else:
            V_store[i] = V
        Vr2_speed[i] = np.linalg.norm(Vr2)
        V = V_force  # the airflow of the force model

        b_w = chord_vec(al)[0]
        n_w = normal_vec(al)[0]
        if Vr2_speed[i] > 0.0:
            alpha_e_r2[i] = np.arccos(np.clip(-(b_w @ Vr2) / Vr2_speed[i], -1.0, 1.0))
        ahd, ahdd = pitch_rates(pitch_rate, beta_r, st)

        dF_tra_w, _ = strip_translational(V, b_w, n_w, c, dr, rho, k_L, k_D)
        dF_rot_w = strip_rotational(V, n_w, c, e, dr, rho, ahd)
        dF_adm_w = strip_added_mass(n_w, r, c, e, dr, rho, al, dphi, ddphi, ahd, ahdd, added_mass)

        # body frame, strip by strip
        yw_b = R @ YHAT
        b_b = R @ b_w
        for name, dFw, arm in (
            ("translational", dF_tra_w, d),
            ("rotational", dF_rot_w, h),
            ("added_mass", dF_adm_w, h),
        ):
            # row j of each (ns, 3) array is strip j (vectorised over strips)
            dF_b = dFw @ R.T  # R @ dF_w for every strip
            lever = l1_b[None, :] + r[:, None] * yw_b[None, :] + arm[:, None] * b_b[None, :]
            dM_b = np.cross(lever, dF_b)
            # explicitly reflected left wing: F_left = P F_right, M_left = -P M_right
            dF_left = dF_b @ P_MIRROR.T
            dM_left = -(dM_b @ P_MIRROR.T)
            out["force_" + name][i] = dF_b.sum(axis=0) + dF_left.sum(axis=0)
            out["moment_" + name][i] = dM_b.sum(axis=0) + dM_left.sum(axis=0)

        # inertial force and power: p = r R yhat
        vel = r[:, None] * (dR @ YHAT)[None, :]
        acc = r[:, None] * (ddR @ YHAT)[None, :]
        dm = sigma * c * dr
        dF_inr = -dm[:, None] * acc
        dP_inr = dm * np.sum(acc * vel, axis=1)
        F_inr_R = dF_inr.sum(axis=0)
        out["inertial_force"][i] = F_inr_R + P_MIRROR @ F_inr_R
        # left wing: reflected velocity and acceleration, same power
        accL = acc @ P_MIRROR.T
        velL = vel @ P_MIRROR.T
        inertial_power[i] = dP_inr.sum() + np.sum(dm * np.sum(accL * velL, axis=1))

    force = out["force_translational"] + out["force_rotational"] + out["force_added_mass"]
    moment = out["moment_translational"] + out["moment_rotational"] + out["moment_added_mass"]

    # -------------------------- power (docs/model.md section 7) --------------------------------
    beta_s = np.asarray(states["beta"][0], dtype=float)
    phi_s = np.asarray(states["phi"][0], dtype=float)
    chi_s = np.asarray(states["chi"][0], dtype=float)
    u_s = np.asarray(states["u"][0], dtype=float)
    w_s = np.asarray(states["w"][0], dtype=float)
    if phi_pp is None:
        phi_pp = float(phi_s.max() - phi_s.min())
    beta_bar = float(np.mean(beta_s))
    u_bar = float(np.mean(u_s))
    w_bar = float(np.mean(w_s))
    Vb2 = u_bar**2 + w_bar**2
    W = mass * g
    if phi_pp > 0.0 and np.cos(beta_bar) > 0.0:
        V_ind0 = float(np.sqrt(W / (2.0 * rho * phi_pp * R_span**2 * np.cos(beta_bar))))
        V_ind = float(np.sqrt(-Vb2 / 2.0 + np.sqrt((k_induced * V_ind0) ** 4 + Vb2**2 / 4.0)))
    else:
        V_ind0 = float("nan")
        V_ind = float("nan")

    V_bar = float(np.mean(Vr2_speed))
    Re = rho * c_bar * V_bar / mu
    CD_pro = 7.0 / np.sqrt(Re)

    profile_power = np.zeros(N)
    F_pro_z = np.zeros(N)
    if np.isfinite(V_ind):
        for i in range(N):
            R = R_store[i]
            g_w = R.T @ ZHAT
            Vr = V_store[i] + V_ind * g_w[None, :]
            Vr_mag = np.sqrt(np.sum(Vr * Vr, axis=1))
            dP = 0.5 * rho * CD_pro * Vr_mag**3 * c * dr
            dFpro_w = (0.5 * rho * CD_pro * Vr_mag * c * dr)[:, None] * Vr  # |Vr|^2 Vr_hat
            Fpro_b = R @ dFpro_w.sum(axis=0)
            Fpro_b_both = Fpro_b + P_MIRROR @ Fpro_b
            profile_power[i] = 2.0 * dP.sum()
            F_pro_z[i] = Fpro_b_both[2]
        F_up = -float(np.mean(F_pro_z))
        P_profile = float(np.mean(profile_power))
        P_induced = V_ind * (W - F_up)
    else:
        profile_power[:] = np.nan
        F_up = float("nan")
        P_profile = float("nan")
        P_induced = float("nan")

    parasite_power = np.zeros(N)
    chi_e_s = np.zeros(N)
    for i in range(N):
        Vbs = np.hypot(u_s[i], w_s[i])
        chi_e = chi_s[i] + np.arctan2(w_s[i], u_s[i])
        if chi_e > np.pi / 2.0:
            chi_e = np.pi - chi_e
        elif chi_e < -np.pi / 2.0:
            chi_e = -np.pi - chi_e
        chi_e_s[i] = chi_e
        if Vbs == 0.0:
            continue
        CDb = 0.977 * chi_e**2 + 0.1
        Sb = np.pi / 4.0 * body_length * w_body * np.cos(chi_e)
        parasite_power[i] = 0.5 * rho * CDb * Sb * Vbs**3
    P_parasite = float(np.mean(parasite_power))

    res = dict(out)
    res.update(
        t=np.arange(N) * (period / N),
        force=force,
        moment=moment,
        inertial_power=inertial_power,
        mean_abs_inertial_power=float(np.mean(np.abs(inertial_power))),
        profile_power=profile_power,
        parasite_power=parasite_power,
        P_profile=P_profile,
        P_induced=P_induced,
        P_parasite=P_parasite,
        P_total=P_profile + P_induced + P_parasite,
        V_ind=V_ind,
        V_ind0=V_ind0,
        Re=float(Re),
        CD_pro=float(CD_pro),
        F_up=F_up,
        speed_r2=Vr2_speed,
        alpha_e_r2=alpha_e_r2,
        chi_e=chi_e_s,
        body_speed=np.hypot(u_s, w_s),
        S=S,
        R=R_span,
        r2=r2,
        c_bar=c_bar,
        phi_pp=phi_pp,
    )
    return res


# ---------------------------------------------------------------------------------------------
# General coefficient sets and the term decomposition (docs/model.md section 4.8)
# ---------------------------------------------------------------------------------------------

BASIS = ("sin_cos", "sin2_cos", "sin3", "one", "sin_w", "cos_w")


def basis_functions(ar, w):
    """The six polar basis functions at folded angles ``ar`` (rad), written out literally."""
    ar = np.asarray(ar, dtype=float)
    return np.stack(
        [
            np.sin(ar) * np.cos(ar),
            np.sin(ar) ** 2 * np.cos(ar),
            np.sin(ar) ** 3,
            np.ones_like(ar),
            np.sin(w * ar),
            np.cos(w * ar),
        ]
    )


def _gauss_chord(lo, hi, npts=4):
    """Gauss-Legendre nodes and weights on ``[lo, hi]``, split at 0 (exact for the piecewise
    polynomials ``|x| x`` and ``|x| x^2``)."""
    xg, wg = np.polynomial.legendre.leggauss(npts)
    pieces = [(lo, min(hi, 0.0)), (max(lo, 0.0), hi)]
    xs, ws = [], []
    for a, b in pieces:
        if b > a:
            xs.append(0.5 * (b - a) * xg + 0.5 * (b + a))
            ws.append(0.5 * (b - a) * wg)
    if not xs:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(xs), np.concatenate(ws)


def reference_terms(
    r,
    c,
    e,
    dr,
    *,
    hinge_xz,
    states,
    beta_r,
    lift_w=2.0,
    drag_w=2.0,
    k_L=1.0,
    k_D=1.0,
    rho=1.184,
    added_mass="potential_flow",
    pitch_rate="planar",
    spanwise_flow="kept",
):
    """The term forces and moments of docs/model.md section 4.8, slowly and plainly.

    For each flat coefficient name (``"C_L.<kind>"``, ``"C_D.<kind>"``, ``"C_R"``,
    ``"added_mass.translational"``, ``"added_mass.pitch"``, ``"rotational_drag"``), the force and
    moment of both wings (body frame, about the COM, left wing reflected explicitly) with that
    coefficient at 1 and the others at 0. Lift and drag use the literal ``arccos`` angle and the
    ``q`` lift direction of :func:`strip_translational`; the rotational damping is a
    Gauss-Legendre quadrature over each strip's chord of ``-(1/2) rho |x w_p| x w_p dx n`` with
    its lever ``(l1 + r yw + x b)``. No Wagner delay.

    Returns
    -------
    dict
        name -> ``(force, moment)``, each (N, 3).
    """
    r = np.asarray(r, dtype=float)
    c = np.asarray(c, dtype=float)
    e = np.asarray(e, dtype=float)
    dr = np.broadcast_to(np.asarray(dr, dtype=float), r.shape).astype(float)
    N = _check_states(states)
    d = e - c / 4.0
    h = e - c / 2.0
    l1_l = np.array([float(hinge_xz[0]), 0.0, float(hinge_xz[1])])
    names = [f"C_L.{k}" for k in BASIS] + [f"C_D.{k}" for k in BASIS]
    names += ["C_R", "added_mass.translational", "added_mass.pitch", "rotational_drag"]
    out = {k: (np.zeros((N, 3)), np.zeros((N, 3))) for k in names}
    rvec = r[:, None] * YHAT[None, :]
    chords = [_gauss_chord(ej - cj, ej) for cj, ej in zip(c, e, strict=True)]
    for i in range(N):
        st = _sample(states, i)
        chi, dchi, _ = st["chi"]
        al = st["alpha"][0]
        phi, dphi, ddphi = st["phi"]
        R, dR, _ = wing_rotation(beta_r, st["beta"], st["phi"], st["theta"])
        Omega = vee(R.T @ dR)
        l1_b = Ry(chi) @ l1_l
        Vb_w = R.T @ np.array([st["u"][0], 0.0, st["w"][0]])
        hinge_w = R.T @ np.cross(np.array([0.0, dchi, 0.0]), l1_b)
        V = -(Vb_w[None, :] + hinge_w[None, :] + np.cross(Omega[None, :], rvec))
        if spanwise_flow == "removed":
            V = V.copy()
            V[:, 1] = 0.0
        b_w = chord_vec(al)[0]
        n_w = normal_vec(al)[0]
        ahd, ahdd = pitch_rates(pitch_rate, beta_r, st)
        speed, Vhat, ok = _unit_rows(V)
        alpha_e = np.arccos(np.clip(-(Vhat @ b_w), -1.0, 1.0))
        ar = np.where(alpha_e <= np.pi / 2.0, alpha_e, np.pi - alpha_e)
        Vn = Vhat @ n_w
        q = Vn[:, None] * np.cross(np.cross(Vhat, n_w[None, :]), Vhat)
        qn = np.sqrt(np.sum(q * q, axis=1))
        Lhat = np.zeros_like(q)
        okq = qn > 1e-300
        Lhat[okq] = q[okq] / qn[okq, None]
        dyn = 0.5 * rho * speed**2 * c * dr * ok
        fl = basis_functions(ar, lift_w)
        fd = basis_functions(ar, drag_w)
        per_strip = {}
        for k, kind in enumerate(BASIS):
            per_strip[f"C_L.{kind}"] = ((k_L * dyn * fl[k])[:, None] * Lhat, d)
            per_strip[f"C_D.{kind}"] = ((k_D * dyn * fd[k])[:, None] * Vhat, d)
        per_strip["C_R"] = (strip_rotational(V, n_w, c, e, dr, rho, ahd), h)
        zero = 0.0
        per_strip["added_mass.translational"] = (
            strip_added_mass(n_w, r, c, e, dr, rho, al, dphi, ddphi, ahd, zero, added_mass),
            h,
        )
        per_strip["added_mass.pitch"] = (
            strip_added_mass(n_w, r, c, e, dr, rho, al, zero, zero, zero, ahdd, added_mass),
            h,
        )
        yw_b = R @ YHAT
        b_b = R @ b_w
        for name, (dFw, arm) in per_strip.items():
            dF_b = dFw @ R.T
            lever = l1_b[None, :] + r[:, None] * yw_b[None, :] + arm[:, None] * b_b[None, :]
            dM_b = np.cross(lever, dF_b)
            F, M = out[name]
            F[i] = dF_b.sum(axis=0) + P_MIRROR @ dF_b.sum(axis=0)
            M[i] = dM_b.sum(axis=0) - P_MIRROR @ dM_b.sum(axis=0)
        # rotational damping, chordwise quadrature strip by strip (C_rd = 1)
        n_b = R @ n_w
        Fd = np.zeros(3)
        Md = np.zeros(3)
        for j in range(r.shape[0]):
            x, wq = chords[j]
            dFx = -0.5 * rho * np.abs(x * ahd) * (x * ahd) * wq * dr[j]  # along n, per node
            f = dFx.sum() * n_b
            lever = l1_b[None, :] + r[j] * yw_b[None, :] + x[:, None] * b_b[None, :]
            Fd += f
            Md += np.cross(lever, dFx[:, None] * n_b[None, :]).sum(axis=0)
        F, M = out["rotational_drag"]
        F[i] = Fd + P_MIRROR @ Fd
        M[i] = Md - P_MIRROR @ Md
    return out


# ---------------------------------------------------------------------------------------------
# Second formulation, for self-checks: one wing entirely in the body frame
# ---------------------------------------------------------------------------------------------


def single_wing_body_frame(
    r,
    c,
    e,
    dr,
    *,
    hinge_xz,
    states,
    beta_r,
    mirror=False,
    k_L=1.0,
    k_D=1.0,
    rho=1.184,
    added_mass="potential_flow",
    pitch_rate="planar",
    spanwise_flow="kept",
):
    """Aerodynamic force and moment of ONE wing, computed entirely in the body frame.

    The wing is described by the matrix ``M = R_w^b`` (right wing) or ``M = P R_w^b``
    (``mirror=True``: the left wing built explicitly as the reflection of the right one in the
    sagittal plane; ``M`` is then improper). Positions are differentiated directly: the hinge
    ``l1 = P^m Ry(chi) l1_l`` moves at ``P^m dRy(chi) chi' l1_l``, the axis point ``r M yhat``
    at ``r M' yhat``. Chord and normal are ``M b`` and ``M n``; the exact pitch rate is
    ``(d(M b)/dt) . (M n)``. Cross products and the reflection commute in the way the
    formulas need (``q`` is a double cross product, hence a proper vector), so this gives the
    left wing without using the mirror rule.

    Returns
    -------
    dict
        ``"force_<comp>"`` and ``"moment_<comp>"`` (N, 3) in the body frame, about the COM.
    """
    r = np.asarray(r, dtype=float)
    c = np.asarray(c, dtype=float)
    e = np.asarray(e, dtype=float)
    dr = np.broadcast_to(np.asarray(dr, dtype=float), r.shape).astype(float)
    N = _check_states(states)
    d = e - c / 4.0
    h = e - c / 2.0
    Pm = P_MIRROR if mirror else np.eye(3)
    l1_l = np.array([float(hinge_xz[0]), 0.0, float(hinge_xz[1])])
    out = {
        f"{q}_{k}": np.zeros((N, 3))
        for q in ("force", "moment")
        for k in ("translational", "rotational", "added_mass")
    }
    for i in range(N):
        st = _sample(states, i)
        chi, dchi, _ = st["chi"]
        al, dal, ddal = st["alpha"]
        _, dphi, ddphi = st["phi"]
        R, dR, ddR = wing_rotation(beta_r, st["beta"], st["phi"], st["theta"])
        M, dM = Pm @ R, Pm @ dR
        hinge = Pm @ (Ry(chi) @ l1_l)
        hinge_vel = Pm @ (dRy(chi) @ l1_l) * dchi
        span = M @ YHAT
        b, b_a, b_aa = chord_vec(al)
        nv, n_a, _ = normal_vec(al)
        bb = M @ b
        nb = M @ nv
        Vbody = np.array([st["u"][0], 0.0, st["w"][0]])
        V = -(Vbody[None, :] + hinge_vel[None, :] + r[:, None] * (dM @ YHAT)[None, :])
        if spanwise_flow == "removed":
            V = V - (V @ span)[:, None] * span[None, :]
        if pitch_rate == "planar":
            ahd, ahdd = dal - st["beta"][1], ddal - st["beta"][2]
        else:
            ddM = Pm @ ddR
            db = dM @ b + M @ b_a * dal
            ddb = ddM @ b + 2.0 * (dM @ b_a) * dal + M @ (b_aa * dal**2 + b_a * ddal)
            dn = dM @ nv + M @ n_a * dal
            ahd = float(db @ nb)
            ahdd = float(ddb @ nb + db @ dn)
        dF = {
            "translational": strip_translational(V, bb, nb, c, dr, rho, k_L, k_D)[0],
            "rotational": strip_rotational(V, nb, c, e, dr, rho, ahd),
            "added_mass": strip_added_mass(
                nb, r, c, e, dr, rho, al, dphi, ddphi, ahd, ahdd, added_mass
            ),
        }
        arms = {"translational": d, "rotational": h, "added_mass": h}
        for k, f in dF.items():
            lever = hinge[None, :] + r[:, None] * span[None, :] + arms[k][:, None] * bb[None, :]
            out["force_" + k][i] = f.sum(axis=0)
            out["moment_" + k][i] = np.cross(lever, f).sum(axis=0)
    return out


# ---------------------------------------------------------------------------------------------
# Example inputs (also used by the self-check tests)
# ---------------------------------------------------------------------------------------------


def example_coeffs():
    """A Table-S6-like set of Fourier coefficients (rad, m/s)."""
    return {
        "chi": [0.5, 0.02, -0.01, 0.005, 0.03, 0.004, -0.002],
        "beta": [0.7, -0.03, 0.01, 0.0, -0.02, 0.006, 0.001],
        "phi": [0.35, 0.9, 0.05, -0.02, 0.1, -0.04, 0.01],
        "theta": [0.02, 0.05, -0.08, 0.01, 0.03, 0.02, -0.01],
        "alpha": [1.3, 0.15, 0.04, -0.02, -0.6, 0.05, 0.02],
        "u": [1.5, 0.1, 0.05, 0.0, 0.05, -0.02, 0.0],
        "w": [0.05, 0.03, -0.02, 0.0, 0.04, 0.01, 0.0],
    }


def example_wing(ns=40, R=0.045):
    """A tapered example wing: (r, c, e, dr) in metres."""
    dr = R / ns
    r = (np.arange(ns) + 0.5) * dr
    x = r / R
    c = 0.02 * (1.0 - 0.6 * x) * np.sqrt(np.clip(1.0 - x**8, 0.0, None)) + 0.002
    e = 0.3 * c + 0.001 * x
    return r, c, e, np.full(ns, dr)


def example_body():
    """Example body keyword arguments for :func:`reference_evaluate`."""
    return dict(mass=1.6e-3, wing_mass=0.08e-3, body_length=0.035, hinge_xz=(0.004, -0.002))


def _selfcheck():  # pragma: no cover - run by hand
    rng = np.random.default_rng(0)
    # rotations
    for _ in range(20):
        a, b_ = rng.uniform(-3, 3, 2)
        for Rf in (Rx, Ry, Rz):
            Q = Rf(a)
            assert np.allclose(Q.T @ Q, np.eye(3)) and np.isclose(np.linalg.det(Q), 1.0)
            assert np.allclose(Rf(a) @ Rf(b_), Rf(a + b_)) and np.allclose(Q.T, Rf(-a))
        beta, phi, theta = rng.uniform(-1, 1, 3)
        tip = Ry(-beta) @ np.array(
            [-np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta), np.sin(theta)]
        )
        assert np.allclose(
            wing_rotation(0.0, (beta, 0, 0), (phi, 0, 0), (theta, 0, 0))[0] @ YHAT, tip
        )
    print("rotations: ok")

    # time derivatives of R against central differences
    co = example_coeffs()
    n = 25.0
    t0, hstep = 0.0123, 1e-6

    def Rt(t):
        s = {k: fourier_eval(co[k], n, t) for k in ("beta", "phi", "theta")}
        return wing_rotation(
            0.05, *(tuple(float(v) for v in s[k]) for k in ("beta", "phi", "theta"))
        )

    Rp, Rm, R0 = Rt(t0 + hstep), Rt(t0 - hstep), Rt(t0)
    fd1 = (Rp[0] - Rm[0]) / (2 * hstep)
    fd2 = (Rp[1] - Rm[1]) / (2 * hstep)
    print("dR  fd rel err:", np.abs(fd1 - R0[1]).max() / np.abs(R0[1]).max())
    print("ddR fd rel err:", np.abs(fd2 - R0[2]).max() / np.abs(R0[2]).max())

    # flat plate translating at fixed alpha
    r, c, e, dr = example_wing()
    N = 8
    U, alpha = 2.0, 0.6
    const = {k: [0.0] * 7 for k in NAMES}
    const["alpha"][0] = alpha
    const["u"][0] = U
    res = reference_evaluate(
        r, c, e, dr, states=fourier_states(const, n, N), period=1 / n, beta_r=0.0, **example_body()
    )
    S = np.sum(c * dr)
    q = 0.5 * 1.184 * U**2 * 2 * S
    expect = np.array([-q * drag_coefficient(alpha), 0.0, -q * lift_coefficient(alpha)])
    print("flat plate: force", res["force"][0], "expected", expect)
    assert np.allclose(res["force"], expect[None, :], rtol=1e-12, atol=1e-15)

    # mirror rule vs explicitly reflected left wing, full kinematics
    N = 32
    states = fourier_states(co, n, N)
    for opts in (
        dict(added_mass="potential_flow", pitch_rate="planar", spanwise_flow="kept"),
        dict(added_mass="as_printed", pitch_rate="exact", spanwise_flow="removed"),
    ):
        res = reference_evaluate(
            r, c, e, dr, states=states, period=1 / n, beta_r=0.05, **example_body(), **opts
        )
        kw = dict(hinge_xz=example_body()["hinge_xz"], states=states, beta_r=0.05, **opts)
        right = single_wing_body_frame(r, c, e, dr, mirror=False, **kw)
        left = single_wing_body_frame(r, c, e, dr, mirror=True, **kw)
        for k in (
            "force_translational",
            "force_rotational",
            "force_added_mass",
            "moment_translational",
            "moment_rotational",
            "moment_added_mass",
        ):
            tot = right[k] + left[k]
            err = np.abs(tot - res[k]).max() / np.abs(res[k]).max()
            assert err < 1e-12, (k, err)
        print("mirror/body-frame cross-check ok for", opts)

    res = reference_evaluate(
        r, c, e, dr, states=fourier_states(co, n, 256), period=1 / n, beta_r=0.05, **example_body()
    )
    print(
        "mean inertial force / max:",
        np.abs(res["inertial_force"].mean(0)).max() / np.abs(res["inertial_force"]).max(),
    )
    print(
        "mean inertial power / mean|P|:",
        res["inertial_power"].mean() / res["mean_abs_inertial_power"],
    )
    print("mean force", res["force"].mean(0), "mean moment", res["moment"].mean(0))
    print(
        {
            k: res[k]
            for k in (
                "P_profile",
                "P_induced",
                "P_parasite",
                "P_total",
                "V_ind",
                "V_ind0",
                "Re",
                "mean_abs_inertial_power",
            )
        }
    )
    print("self-check passed")


if __name__ == "__main__":  # pragma: no cover
    _selfcheck()
