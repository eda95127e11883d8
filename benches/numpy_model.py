"""A plain, vectorised numpy implementation of the mothbem blade-element model.

This is the baseline of the performance benchmark (``bench_core.py``) and a second, independent
check of the Rust kernel (``tests/test_numpy_model_agreement.py``). It is written from
``docs/model.md`` sections 1-7 alone, the way one would write the model in numpy without Rust: the
kinematics are sampled at N phases, every per-strip quantity is an ``(N, n_strips)`` array (or
``(N, n_strips, 3)`` for vectors, in the wing frame), and the wingstroke means are plain
averages. It implements the default model only: potential-flow added mass, planar pitch rate
``alpha_h' = alpha' - beta'``, spanwise flow kept.

What is computed, per docs/model.md section:

1. Frames: ``R_w^b = Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta)`` as (N, 3, 3) stacks of the
   elementary rotations; its first and second time derivatives by the product rule (used for the
   inertial terms). Left wing by the mirror rule: both-wing totals ``F = (2 F_x, 0, 2 F_z)``,
   ``M = (0, 2 M_y, 0)``.
2. Kinematics: the third-order Fourier series and their analytic first and second derivatives.
3. Morphology: strips ``r, c, e, dr`` of :class:`mothbem.Wing`; ``d = e - c/4``, ``h = e - c/2``.
4. Strip forces in the wing frame: airflow ``V = -(V_b + omega_b x l1 + Omega x r yhat)``,
   ``Omega`` from docs/model.md's closed form; translational (lift along ``q/|q|``, drag along
   ``Vhat``), rotational, added mass.
5. Moments about the COM: ``(l1 + r yw + d b) x dF`` (``h`` for rotational and added mass),
   taken from the three strip sums ``sum dF``, ``sum r dF``, ``sum d dF`` as docs/model.md section 5
   says.
6. Inertial force and power of the wing mass spread over the area, from ``p = r R yhat``.
7. Profile, induced and parasite power.

Choices where docs/model.md leaves room (see also the benchmark report):

* ``phi_pp`` (in V_ind0 [39]) is the exact max - min of the phi series over a period (dense grid
  refined by Newton steps on ``phi' = 0``), not the max - min of the N samples.
* ``beta_bar``, ``u_bar``, ``w_bar`` are the series' a0 (the wingstroke means).
* ``V_bar`` in Re [36] is the mean of ``|A + B r2|`` with ``V`` evaluated exactly at ``r = r2``
  (V is linear in r), spanwise component included.
* Profile power: ``V_r = V + V_ind g_hat`` per strip (``g_hat = +z_b`` in ``w``), both wings.
  ``F_up`` = mean of ``-z_b`` component of the both-wing profile-drag force.
* Parasite power: per sample ``|V_b| = sqrt(u^2 + w^2)`` and ``chi_e = chi + atan2(w, u)``,
  reflected as docs/model.md says, then averaged.
* Undefined induced speed (``phi_pp == 0`` or ``cos beta_bar <= 0``): induced, profile and total
  power are NaN.
"""

from __future__ import annotations

import math

import numpy as np

RHO, MU, G, RHO_BODY, K_IND = 1.184, 1.849e-5, 9.81, 1000.0, 1.2

_VARS = ("chi", "beta", "phi", "theta", "alpha", "u", "w")


# ---------------------------------------------------------------------------------------------
# Section 2: kinematics
# ---------------------------------------------------------------------------------------------
def fourier_samples(table: np.ndarray, n: float, t: np.ndarray) -> np.ndarray:
    """Series values and first two time derivatives: (7, 7) table -> (3, 7, N) array.

    ``table[i] = [a0, a1, a2, a3, b1, b2, b3]``,
    ``x(t) = a0 + sum_k a_k cos(2 pi k n t) + b_k sin(2 pi k n t)``.
    """
    a0, a, b = table[:, 0], table[:, 1:4], table[:, 4:7]
    om = 2.0 * np.pi * n * np.arange(1, 4)  # (3,)
    ph = om[:, None] * t[None, :]  # (3, N)
    cos, sin = np.cos(ph), np.sin(ph)
    x = a0[:, None] + a @ cos + b @ sin
    dx = a @ (-om[:, None] * sin) + b @ (om[:, None] * cos)
    ddx = -(a @ (om[:, None] ** 2 * cos) + b @ (om[:, None] ** 2 * sin))
    return np.stack([x, dx, ddx])


def series_peak_to_peak(row: np.ndarray, n: float = 1.0) -> float:
    """Exact max - min of one series over a period (grid of 2048, then Newton on x' = 0)."""
    period = 1.0 / n
    t = np.arange(2048) * period / 2048
    tab = np.zeros((7, 7))
    tab[0] = row

    def state(ti: float):
        return fourier_samples(tab, n, np.array([ti]))[:, 0, 0]

    x = fourier_samples(tab, n, t)[0, 0]
    ext = []
    for i, better in ((int(np.argmax(x)), max), (int(np.argmin(x)), min)):
        ti = t[i]
        for _ in range(30):
            _, d1, d2 = state(ti)
            if d2 == 0.0:
                break
            step = d1 / d2
            ti -= step
            if abs(step) < 1e-15 * period:
                break
        ext.append(better(x[i], state(ti)[0]))  # a Newton step that wandered is not kept
    return float(ext[0] - ext[1])


# ---------------------------------------------------------------------------------------------
# Section 1: rotations (standard active matrices) and their derivatives w.r.t. the angle
# ---------------------------------------------------------------------------------------------
def _stack(rows) -> np.ndarray:
    """Build an (N, 3, 3) stack from nested lists of (N,) arrays / scalars."""
    n = max(np.size(x) for row in rows for x in row)
    return np.stack(
        [np.stack([np.broadcast_to(x, (n,)) for x in row], axis=-1) for row in rows], axis=-2
    )


def rx(a, deriv: int = 0) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(c), np.ones_like(c)
    if deriv == 0:
        return _stack([[o, z, z], [z, c, -s], [z, s, c]])
    if deriv == 1:
        return _stack([[z, z, z], [z, -s, -c], [z, c, -s]])
    return _stack([[z, z, z], [z, -c, s], [z, -s, -c]])


def ry(a, deriv: int = 0) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(c), np.ones_like(c)
    if deriv == 0:
        return _stack([[c, z, s], [z, o, z], [-s, z, c]])
    if deriv == 1:
        return _stack([[-s, z, c], [z, z, z], [-c, z, -s]])
    return _stack([[-c, z, -s], [z, z, z], [s, z, -c]])


def rz(a, deriv: int = 0) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(c), np.ones_like(c)
    if deriv == 0:
        return _stack([[c, -s, z], [s, c, z], [z, z, o]])
    if deriv == 1:
        return _stack([[-s, -c, z], [c, -s, z], [z, z, z]])
    return _stack([[-c, s, z], [-s, -c, z], [z, z, z]])


def wing_rotation(beta_r: float, beta, phi, theta):
    """``R_w^b`` and its first and second time derivatives, each (N, 3, 3).

    ``beta, phi, theta`` are (x, x', x'') triples of (N,) arrays.
    """
    (b0, b1, b2), (p0, p1, p2), (q0, q1, q2) = beta, phi, theta
    X0 = rx(np.array([beta_r]))[0]
    # A = Ry(-beta), B = Rz(phi), C = Rx(theta) with chain-rule time derivatives
    A = ry(-b0)
    dA = -b1[:, None, None] * ry(-b0, 1)
    ddA = -b2[:, None, None] * ry(-b0, 1) + (b1**2)[:, None, None] * ry(-b0, 2)
    B = rz(p0)
    dB = p1[:, None, None] * rz(p0, 1)
    ddB = p2[:, None, None] * rz(p0, 1) + (p1**2)[:, None, None] * rz(p0, 2)
    C = rx(q0)
    dC = q1[:, None, None] * rx(q0, 1)
    ddC = q2[:, None, None] * rx(q0, 1) + (q1**2)[:, None, None] * rx(q0, 2)
    R = X0 @ A @ B @ C
    dR = X0 @ (dA @ B @ C + A @ dB @ C + A @ B @ dC)
    ddR = X0 @ (
        ddA @ B @ C + A @ ddB @ C + A @ B @ ddC + 2.0 * (dA @ dB @ C + dA @ B @ dC + A @ dB @ dC)
    )
    return R, dR, ddR


def _apply(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(N, 3, 3) @ (N, 3) -> (N, 3)."""
    return np.einsum("nij,nj->ni", M, v)


def _unit(v: np.ndarray):
    """Unit vectors along the last axis and their norms; zero where the norm is zero."""
    norm = np.sqrt(np.sum(v * v, axis=-1))
    safe = np.where(norm > 0.0, norm, 1.0)
    return np.where((norm > 0.0)[..., None], v / safe[..., None], 0.0), norm


# ---------------------------------------------------------------------------------------------
# The model
# ---------------------------------------------------------------------------------------------
def numpy_evaluate(
    moth,
    kin,
    k_L: float = 1.0,
    k_D: float = 1.0,
    n_samples: int | None = None,
    *,
    rho: float = RHO,
    mu: float = MU,
    g: float = G,
    rho_body: float = RHO_BODY,
    k_induced: float = K_IND,
    phi_pp: str = "exact",
) -> dict:
    """One wingstroke of both wings (default model switches), all in the body frame.

    Parameters
    ----------
    moth : mothbem.Moth
    kin : mothbem.Kinematics
        Fourier kinematics (the coefficient table, ``n`` and ``beta_r`` are used).
    k_L, k_D : float
        Trim factors on C_L and C_D.
    n_samples : int, optional
        Samples per wingstroke N; by default ``mothbem.DEFAULT_N_SAMPLES`` (as ``mb.evaluate``).
    rho, mu, g, rho_body, k_induced : float
        Air density (kg m^-3), viscosity (Pa s), g (m s^-2), body density (kg m^-3), induced-power
        factor k.
    phi_pp : {"exact", "sampled"}
        The sweep amplitude in V_ind0 [39]: the series' exact max - min over a period (docs/model.md
        section 2's definition, default) or the max - min of the N samples (what the Rust kernel
        does, so its V_ind0 depends slightly on N).

    Returns
    -------
    dict
        ``force_mean``, ``moment_mean`` (3,) (N, N m); ``components`` {name: (force_mean,
        moment_mean)}; ``force``, ``moment`` (N, 3) series; ``inertial_force`` (N, 3),
        ``inertial_power`` (N,), ``mean_abs_inertial_power`` (W); ``power`` dict of
        ``profile, induced, parasite, total`` (W) plus ``induced_speed``,
        ``induced_speed_hover``, ``reynolds``, ``cd_profile``, ``profile_lift``.
    """
    wing, body = moth.wing, moth.body
    r, c, e, dr = (np.asarray(x, dtype=float) for x in (wing.r, wing.c, wing.e, wing.dr))
    d = e - c / 4.0  # quarter chord from the axis (toward the LE > 0)
    h = e - c / 2.0  # half chord
    S = float(np.sum(c * dr))
    R_len = float(r[-1] + dr[-1] / 2.0)
    r2 = math.sqrt(float(np.sum(c * r**2 * dr)) / S)
    m_t, m_w = body.mass, body.wing_mass
    hx, hz = body.hinge

    table = np.asarray(kin.as_array(), dtype=float)
    n, beta_r = float(kin.n), float(kin.beta_r)
    if n_samples is None:
        from mothbem import DEFAULT_N_SAMPLES as n_samples
    N = int(n_samples)
    t = np.arange(N) / (n * N)
    X = fourier_samples(table, n, t)  # (3, 7, N)
    chi, beta, phi, theta, alpha, u, w = (X[:, i] for i in range(7))

    # -- frames --------------------------------------------------------------------------
    R, dR, ddR = wing_rotation(beta_r, beta, phi, theta)
    Rt = np.transpose(R, (0, 2, 1))  # R_b^w
    yhat = np.array([0.0, 1.0, 0.0])
    zeros = np.zeros(N)

    # hinge relative to the COM: l1_b = Ry(chi) l1_l
    l1_b = _apply(ry(chi[0]), np.tile([hx, 0.0, hz], (N, 1)))
    l1_w = _apply(Rt, l1_b)

    # -- section 4: airflow ---------------------------------------------------------------
    Vb_w = _apply(Rt, np.stack([u[0], zeros, w[0]], axis=-1))
    omega_b = np.stack([zeros, chi[1], zeros], axis=-1)
    hinge_vel_w = _apply(Rt, np.cross(omega_b, l1_b))
    # Omega: stroke-plane rotation plus sweep and deviation, in w
    sp_axis_b = -beta[1][:, None] * (rx(np.array([beta_r]))[0] @ yhat)[None, :]
    Omega = _apply(Rt, sp_axis_b) + np.stack(
        [theta[1], phi[1] * np.sin(theta[0]), phi[1] * np.cos(theta[0])], axis=-1
    )
    r_vec = r[:, None] * yhat[None, :]  # (ns, 3)
    V = -((Vb_w + hinge_vel_w)[:, None, :] + np.cross(Omega[:, None, :], r_vec[None, :, :]))
    Vhat, speed = _unit(V)  # (N, ns, 3), (N, ns)

    sa, ca = np.sin(alpha[0]), np.cos(alpha[0])
    bvec = np.stack([ca, zeros, -sa], axis=-1)  # chord, TE -> LE
    nvec = np.stack([-sa, zeros, -ca], axis=-1)  # dorsal normal

    # angle of attack [3]-[4]
    cos_ae = np.clip(-np.sum(bvec[:, None, :] * Vhat, axis=-1), -1.0, 1.0)
    alpha_e = np.arccos(cos_ae)
    alpha_r = np.where(alpha_e <= np.pi / 2, alpha_e, np.pi - alpha_e)
    s_, c_ = np.sin(alpha_r), np.cos(alpha_r)
    CL = k_L * (1.552 * s_ * c_ + 1.725 * s_**2 * c_)
    CD = k_D * (0.0596 * s_ * c_ + 3.598 * s_**3)

    # lift direction q = (Vhat . n)((Vhat x n) x Vhat)
    nb = np.broadcast_to(nvec[:, None, :], V.shape)
    q = np.sum(Vhat * nb, axis=-1)[..., None] * np.cross(np.cross(Vhat, nb), Vhat)
    Lhat, _ = _unit(q)

    cdr = c * dr  # (ns,)
    dF_tra = (0.5 * rho * speed**2 * cdr)[..., None] * (CL[..., None] * Lhat + CD[..., None] * Vhat)
    # rotational [13]-[14]: planar pitch rate
    ah1 = alpha[1] - beta[1]
    ah2 = alpha[2] - beta[2]
    CRc2 = np.pi * (0.75 * c - e) * c
    dF_rot = (rho * CRc2 * dr * speed * ah1[:, None])[..., None] * nvec[:, None, :]
    # added mass [15]-[16], potential-flow pitch term
    coef = (
        (np.pi * rho / 4.0)
        * (
            (phi[2] * sa + phi[1] * ah1 * ca)[:, None] * (r * c**2)[None, :]
            + ah2[:, None] * (h * c**2)[None, :]
        )
        * dr[None, :]
    )
    dF_adm = coef[..., None] * (-nvec[:, None, :])

    # -- section 5: forces and moments, right wing, then both wings in b ---------------------
    def force_moment(dF: np.ndarray, arm: np.ndarray):
        F = dF.sum(axis=1)  # (N, 3) in w
        Fr = np.einsum("s,nsk->nk", r, dF)
        Fa = np.einsum("s,nsk->nk", arm, dF)
        M = np.cross(l1_w, F) + np.cross(yhat[None, :], Fr) + np.cross(bvec, Fa)
        Fb, Mb = _apply(R, F), _apply(R, M)
        both_F = np.stack([2.0 * Fb[:, 0], zeros, 2.0 * Fb[:, 2]], axis=-1)
        both_M = np.stack([zeros, 2.0 * Mb[:, 1], zeros], axis=-1)
        return both_F, both_M

    comps = {
        "translational": force_moment(dF_tra, d),
        "rotational": force_moment(dF_rot, h),
        "added_mass": force_moment(dF_adm, h),
    }
    force = sum(v[0] for v in comps.values())
    moment = sum(v[1] for v in comps.values())

    # -- section 6: inertial force and power ---------------------------------------------------
    sigma = m_w / S  # mass per unit area
    vel_dir = dR @ yhat  # (N, 3): v = r * this
    acc_dir = ddR @ yhat
    Fi = -sigma * np.sum(cdr * r) * acc_dir  # force on the body
    Pi = sigma * np.sum(cdr * r**2) * np.sum(acc_dir * vel_dir, axis=-1)
    inertial_force = np.stack([2.0 * Fi[:, 0], zeros, 2.0 * Fi[:, 2]], axis=-1)
    inertial_power = 2.0 * Pi

    # -- section 7: aerodynamic power -------------------------------------------------------------
    if phi_pp == "exact":
        pp = series_peak_to_peak(table[2], n)
    elif phi_pp == "sampled":
        pp = float(phi[0].max() - phi[0].min())
    else:
        raise ValueError(f"phi_pp must be 'exact' or 'sampled', got {phi_pp!r}")
    beta_bar = table[1, 0]
    u_bar, w_bar = table[5, 0], table[6, 0]
    Vb_mean = math.hypot(u_bar, w_bar)
    defined = pp > 0.0 and math.cos(beta_bar) > 0.0
    if defined:
        V_ind0 = math.sqrt(m_t * g / (2.0 * rho * pp * R_len**2 * math.cos(beta_bar)))
        V_ind = math.sqrt(
            -(Vb_mean**2) / 2.0 + math.sqrt((k_induced * V_ind0) ** 4 + Vb_mean**4 / 4.0)
        )
    else:
        V_ind0 = V_ind = float("nan")
    # Reynolds number from the mean airflow speed at r = r2
    V_r2 = -((Vb_w + hinge_vel_w) + np.cross(Omega, r2 * yhat[None, :]))
    V_bar = float(np.mean(np.sqrt(np.sum(V_r2**2, axis=-1))))
    c_bar = S / R_len
    Re = rho * c_bar * V_bar / mu
    CD_pro = 7.0 / math.sqrt(Re)
    if defined:
        ghat_w = Rt[:, :, 2]  # R_b^w z_b
        Vr = V + V_ind * ghat_w[:, None, :]
        Vr_hat, Vr_mag = _unit(Vr)
        P_pro_t = 2.0 * np.sum(0.5 * rho * CD_pro * Vr_mag**3 * cdr, axis=1)
        dF_pro = (0.5 * rho * CD_pro * Vr_mag**2 * cdr)[..., None] * Vr_hat
        F_pro_b = _apply(R, dF_pro.sum(axis=1))
        F_up = float(np.mean(-2.0 * F_pro_b[:, 2]))  # upward = -z_b
        P_pro = float(np.mean(P_pro_t))
        P_ind = V_ind * (m_t * g - F_up)
    else:
        P_pro_t = np.full(N, np.nan)
        F_up = P_pro = P_ind = float("nan")
    # parasite
    w_b = math.sqrt(6.0 * (m_t - 2.0 * m_w) / (math.pi * body.length * rho_body))
    Vb_mag = np.sqrt(u[0] ** 2 + w[0] ** 2)
    chi_e = chi[0] + np.arctan2(w[0], u[0])
    chi_e = np.where(chi_e > np.pi / 2, np.pi - chi_e, chi_e)
    chi_e = np.where(chi_e < -np.pi / 2, -np.pi - chi_e, chi_e)
    CDb = 0.977 * chi_e**2 + 0.1
    Sb = np.pi / 4.0 * body.length * w_b * np.cos(chi_e)
    P_par_t = np.where(Vb_mag > 0.0, 0.5 * rho * CDb * Sb * Vb_mag**3, 0.0)
    P_par = float(np.mean(P_par_t))

    return {
        "t": t,
        "force": force,
        "moment": moment,
        "force_mean": force.mean(axis=0),
        "moment_mean": moment.mean(axis=0),
        "components": {k: (v[0].mean(axis=0), v[1].mean(axis=0)) for k, v in comps.items()},
        "inertial_force": inertial_force,
        "inertial_power": inertial_power,
        "mean_abs_inertial_power": float(np.mean(np.abs(inertial_power))),
        "power": {
            "profile": P_pro,
            "induced": P_ind,
            "parasite": P_par,
            "total": P_pro + P_ind + P_par,
            "induced_speed": V_ind,
            "induced_speed_hover": V_ind0,
            "reynolds": Re,
            "cd_profile": CD_pro,
            "profile_lift": F_up,
            "induced_defined": defined,
            "phi_pp": pp,
        },
        "profile_power": P_pro_t,
        "parasite_power": P_par_t,
    }


if __name__ == "__main__":
    import mothbem as mb

    moth, kin = mb.example_moth(), mb.example_kinematics()
    out = numpy_evaluate(moth, kin)
    ref = mb.evaluate(moth, kin)
    print("numpy force/mg ", out["force_mean"] / moth.weight())
    print("rust  force/mg ", ref.force_mean / moth.weight())
    print("numpy power", {k: out["power"][k] for k in ("profile", "induced", "parasite", "total")})
    print("rust  power", ref.power)
