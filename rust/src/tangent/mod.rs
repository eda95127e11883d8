//! Exact derivatives of the wingstroke means (docs/model.md section 11): forward mode.
//!
//! The evaluation of [`crate::model::run`] is written once more here, generic over the scalar
//! type, and run on `num_dual`'s vector dual numbers: each input (the Fourier coefficients,
//! `n`, `beta_r`, `k_L`, `k_D`) carries its derivative along up to [`MAX_DIRECTIONS`]
//! directions at once, and every output carries its derivative along the same directions.
//! The strip sums, which dominate the cost, are not run on dual numbers: their derivatives
//! with respect to the six flow projections come from [`crate::aero_grad`] (one matrix
//! product per time step) and enter the dual numbers by the chain rule.
//!
//! Instantiated on `f64`, the same code is an independent evaluation of the model: the tests
//! check it against the kernel's means, and the derivatives against central differences of
//! the kernel.

use crate::aero::{AddedMassPitch, Aero};
use crate::aero_grad::{row, GradTables, GradWeights, TIMES_R};
use crate::bail;
use crate::error::{check_scalar, ModelError};
use crate::kinematics::{check_fourier, extrema, Coeffs, PhaseTable, BETA, ORDER, PHI, U, W};
use crate::model::{Constants, Moth, Options, PitchRate, Spanwise};
use crate::power;
use nalgebra::{Matrix3, Vector3};
use num_dual::DualSVec64;
use rayon::prelude::*;
use std::f64::consts::PI;

pub use crate::real::Real;
pub use body::Body;
use body::{mirror_force, mirror_moment, mirrored, moved, unroll, BodyT};
pub use samples::{sample_loads, SampleLoads};
use series::{phi_pp, Series, State};

mod body;
mod samples;
mod series;

type V<T> = Vector3<T>;
type M<T> = Matrix3<T>;

/// Chunks of samples the means are summed in (in parallel, then in order).
const CHUNKS: usize = 16;

/// Directions per pass; more are done in passes of this many.
pub const MAX_DIRECTIONS: usize = 16;

/// The outputs, in the order of [`Jacobian`]'s rows: the mean aerodynamic force and moment
/// (both wings, body frame, about the COM), the mean inertial force of the wings, the mean body
/// drag, and the mean powers (NaN, with NaN derivatives, where the induced speed is undefined
/// or `with_power` is false).
pub const OUTPUTS: [&str; N_OUT] = [
    "F_x",
    "F_y",
    "F_z",
    "M_x",
    "M_y",
    "M_z",
    "F_inertial_x",
    "F_inertial_y",
    "F_inertial_z",
    "F_body_x",
    "F_body_y",
    "F_body_z",
    "P_inertial",
    "P_profile",
    "P_induced",
    "P_parasite",
    "P_total",
];
pub const N_OUT: usize = 17;

/// One direction in the inputs: the derivative of each input along it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Direction {
    pub coeffs: Coeffs,
    pub n: f64,
    pub beta_r: f64,
    pub k_l: f64,
    pub k_d: f64,
    /// The body's motion beyond the series ([`Body`]).
    pub body: Body,
}

/// The outputs' values and their derivatives along each direction, `d[direction][output]`.
#[derive(Debug, Clone)]
pub struct Jacobian {
    pub value: [f64; N_OUT],
    pub d: Vec<[f64; N_OUT]>,
}

/// The point the derivatives are taken at.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    pub coeffs: Coeffs,
    pub n: f64,
    pub beta_r: f64,
    pub k_l: f64,
    pub k_d: f64,
    /// The body's motion beyond the series ([`Body`]; zero: the source's).
    pub body: Body,
}

#[inline(always)]
fn k<T: Real>(x: f64) -> T {
    T::from(x)
}

#[inline(always)]
fn zero<T: Real>() -> T {
    T::from(0.0)
}

/// `R_w^b = Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta)` (frames::r_wb) from the angles' sines and
/// cosines, multiplied out (28 products instead of the 81 of three general 3x3 products).
#[inline(always)]
fn r_wb<T: Real>((sr, cr): (T, T), (sb, cb): (T, T), (sp, cp): (T, T), (st, ct): (T, T)) -> M<T> {
    // A = Rz(phi) Rx(theta), then B = Ry(-beta) A, then R = Rx(beta_r) B, row by row.
    let a = [[cp, -(sp * ct), sp * st], [sp, cp * ct, -(cp * st)], [zero(), st, ct]];
    let (mut b0, mut b2, mut r1, mut r2) = ([zero(); 3], [zero(); 3], [zero(); 3], [zero(); 3]);
    for j in 0..3 {
        b0[j] = cb * a[0][j] - sb * a[2][j];
        b2[j] = sb * a[0][j] + cb * a[2][j];
        r1[j] = cr * a[1][j] - sr * b2[j];
        r2[j] = sr * a[1][j] + cr * b2[j];
    }
    M::new(b0[0], b0[1], b0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2])
}

#[inline(always)]
fn norm<T: Real>(v: &V<T>) -> T {
    (v.x * v.x + v.y * v.y + v.z * v.z).sqrt()
}

// Small vector algebra written out component by component: on dual numbers nalgebra's generic
// products cost several times these (they were a third of the forward mode's time).

/// Row `i` of `m` dotted with `v`.
#[inline(always)]
fn row_dot<T: Real>(m: &M<T>, i: usize, v: &V<T>) -> T {
    m[(i, 0)] * v.x + m[(i, 1)] * v.y + m[(i, 2)] * v.z
}

/// Row `i` of `m` as a vector.
#[inline(always)]
fn row<T: Real>(m: &M<T>, i: usize) -> V<T> {
    V::new(m[(i, 0)], m[(i, 1)], m[(i, 2)])
}

/// `m^T v`.
#[inline(always)]
fn mtv<T: Real>(m: &M<T>, v: &V<T>) -> V<T> {
    V::new(
        m[(0, 0)] * v.x + m[(1, 0)] * v.y + m[(2, 0)] * v.z,
        m[(0, 1)] * v.x + m[(1, 1)] * v.y + m[(2, 1)] * v.z,
        m[(0, 2)] * v.x + m[(1, 2)] * v.y + m[(2, 2)] * v.z,
    )
}

#[inline(always)]
fn cross<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    V::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// `y x v` for the unit span axis `y`.
#[inline(always)]
fn y_cross<T: Real>(v: &V<T>) -> V<T> {
    V::new(v.z, zero(), -v.x)
}

#[inline(always)]
fn scale<T: Real>(v: &V<T>, s: T) -> V<T> {
    V::new(v.x * s, v.y * s, v.z * s)
}

/// `(a x + b y + c z) h`, component by component.
#[inline(always)]
fn comb<T: Real>((a, x): (&V<T>, T), (b, y): (&V<T>, T), (c, z): (&V<T>, T), h: f64) -> V<T> {
    V::new(
        (a.x * x + b.x * y + c.x * z) * h,
        (a.y * x + b.y * y + c.y * z) * h,
        (a.z * x + b.z * y + c.z * z) * h,
    )
}

/// Per-evaluation constants at `T`.
struct Ctx<'a, T> {
    moth: &'a Moth,
    c: Constants,
    o: Options,
    k_l: T,
    k_d: T,
    v_ind: Option<T>,
    width: f64,
    with_power: bool,
    rx_br_y: V<T>,
    /// `sin`, `cos` of beta_r.
    sc_br: (T, T),
    /// The Wagner factors of the right wing and (with lateral motion) the left, per sample.
    wagner: [Vec<T>; 2],
    /// The body's motion beyond the series.
    body: BodyT<T>,
    /// The gradient tables' strip weights, shared by every chunk (built once by the caller).
    grad_weights: &'a GradWeights,
}

impl<'a, T: Real> Ctx<'a, T> {
    /// The constants of one evaluation at stroke-plane roll `beta_r`; no Wagner factors yet.
    #[allow(clippy::too_many_arguments)]
    fn new(
        moth: &'a Moth, grad_weights: &'a GradWeights, c: &Constants, o: &Options, beta_r: T,
        (k_l, k_d): (T, T), body: BodyT<T>, v_ind: Option<T>, with_power: bool,
    ) -> Self {
        let bd = &moth.body;
        let sc_br = beta_r.sin_cos();
        Ctx {
            moth,
            c: *c,
            o: *o,
            k_l,
            k_d,
            v_ind,
            width: power::body_width(bd.mass - 2.0 * bd.wing_mass, bd.length, c.rho_body),
            with_power,
            rx_br_y: V::new(zero(), sc_br.1, sc_br.0),
            sc_br,
            wagner: [Vec::new(), Vec::new()],
            body,
            grad_weights,
        }
    }
}

/// The wing's frame, motion and airflow at one sample (as [`crate::model`]'s `WingState`).
struct Wing<T> {
    r: M<T>,
    omega: V<T>,
    domega: V<T>,
    l1_w: V<T>,
    a_full: V<T>,
    b_full: V<T>,
    a: V<T>,
    b: V<T>,
    n_w: V<T>,
    b_w: V<T>,
    ah1: T,
    ah2: T,
    sa: T,
    ca: T,
}

#[inline(always)]
fn wing_state<T: Real>(cx: &Ctx<T>, s: &State<T>) -> Wing<T> {
    let bd = &cx.moth.body;
    let z = zero::<T>();
    let (sb, cb) = s.beta.sin_cos();
    let (st, ct) = s.theta.sin_cos();
    let r = r_wb(cx.sc_br, (sb, cb), s.phi.sin_cos(), (st, ct));
    // Angular velocity of the wing frame relative to b, in w, and its derivative.
    let br_y_w = mtv(&r, &cx.rx_br_y);
    let om_a_w = scale(&br_y_w, -s.dbeta);
    let om_b_w = V::new(s.dtheta, s.dphi * st, s.dphi * ct);
    let mut omega = om_a_w + om_b_w;
    let dom_a_w = scale(&br_y_w, -s.ddbeta) - cross(&omega, &om_a_w);
    let dom_b_w = V::new(
        s.ddtheta,
        s.ddphi * st + s.dphi * s.dtheta * ct,
        s.ddphi * ct - s.dphi * s.dtheta * st,
    );
    let mut domega = dom_a_w + dom_b_w;
    // Relative airflow V = A + B r in w [2].
    let (sc, cc) = s.chi.sin_cos();
    let l1_b = V::new(cc * bd.hinge_x + sc * bd.hinge_z, z, cc * bd.hinge_z - sc * bd.hinge_x); // Ry(chi) (x_l, 0, z_l)
    let l1_w = mtv(&r, &l1_b);
    let mut vb_w = scale(&row(&r, 0), s.u) + scale(&row(&r, 2), s.w);
    let mut omb_w = scale(&row(&r, 1), s.dchi);
    if cx.body.lateral {
        // The side-slip; the roll and yaw rates (fixed in b, turning in w) move the hinge and
        // the span, and turn the wing with the body (body::moved has put them in s).
        let (x_w, z_w) = (row(&r, 0), row(&r, 2));
        let om_pr = scale(&x_w, s.p) + scale(&z_w, s.r);
        vb_w += scale(&row(&r, 1), s.v);
        omb_w += om_pr;
        domega += scale(&z_w, s.dr) - cross(&omega, &om_pr);
        omega += om_pr;
    }
    let a_full = -(vb_w + cross(&omb_w, &l1_w));
    let b_full = V::new(omega.z, z, -omega.x); // -(Omega x y)
    let (a, b) = match cx.o.spanwise {
        Spanwise::Kept => (a_full, b_full),
        Spanwise::Removed => (V::new(a_full.x, z, a_full.z), V::new(b_full.x, z, b_full.z)),
    };
    let (sa, ca) = s.alpha.sin_cos();
    let n_w = V::new(-sa, z, -ca);
    let b_w = V::new(ca, z, -sa);
    let (ah1, ah2) = match cx.o.pitch_rate {
        PitchRate::Planar => (s.dalpha - s.dbeta, s.ddalpha - s.ddbeta),
        PitchRate::Exact => (s.dalpha + omega.y, s.ddalpha + domega.y),
    };
    Wing { r, omega, domega, l1_w, a_full, b_full, a, b, n_w, b_w, ah1, ah2, sa, ca }
}

/// Sums over one sample's contributions (divided by the sample count at the end).
#[derive(Debug, Clone, Copy)]
struct Acc<T> {
    force: V<T>,
    moment: V<T>,
    f_inr: V<T>,
    f_body: V<T>,
    p_inr: T,
    p_par: T,
    pro: T,
    fz: T,
    v_r2: T,
}

impl<T: Real> Acc<T> {
    #[inline(always)]
    fn zero() -> Self {
        let (z, zv) = (zero::<T>(), V::new(zero(), zero(), zero()));
        Acc {
            force: zv,
            moment: zv,
            f_inr: zv,
            f_body: zv,
            p_inr: z,
            p_par: z,
            pro: z,
            fz: z,
            v_r2: z,
        }
    }

    #[inline(always)]
    fn add(mut self, o: &Self) -> Self {
        self.force += o.force;
        self.moment += o.moment;
        self.f_inr += o.f_inr;
        self.f_body += o.f_body;
        self.p_inr += o.p_inr;
        self.p_par += o.p_par;
        self.pro += o.pro;
        self.fz += o.fz;
        self.v_r2 += o.v_r2;
        self
    }
}

/// A strip sum and its derivative from the gradient table: row `value`'s sum at weight `w`
/// at the real point, with the derivatives of its first-order expansion in the projections
/// `p` (from the derivative rows starting at `grad`).
#[inline(always)]
fn sum<T: Real>(
    m: &nalgebra::DMatrix<f64>, (value, grad): (usize, usize), w: usize, p: &[T; 6],
) -> T {
    T::taylor(m[(value, w)], &gradient(m, grad, w), p)
}

/// The gradient in the six projections of a strip sum at weight `w` whose derivative rows
/// start at `grad` (`dS/dA_x` at `w`, `dS/dB_x` at [`TIMES_R`] of it).
#[inline(always)]
fn gradient(m: &nalgebra::DMatrix<f64>, grad: usize, w: usize) -> [f64; 6] {
    let wr = TIMES_R[w].expect("a weight with an r column");
    [
        m[(grad, w)],
        m[(grad + 1, w)],
        m[(grad + 2, w)],
        m[(grad, wr)],
        m[(grad + 1, wr)],
        m[(grad + 2, wr)],
    ]
}

/// The translational and rotational strip sums of one sample at `T` (the layout of
/// [`aero::Sums`]): `[tn0, tn1, tnd, tv0, tv1, tv2, tvd, tvrd, rot0, rot1, roth]`.
#[inline(always)]
fn strip_sums<T: Real>(cx: &Ctx<T>, ws: &Wing<T>, k_l: T, gt: &mut GradTables<'_>) -> [T; 11] {
    let proj = [
        ws.b_w.dot(&ws.a),
        ws.n_w.dot(&ws.a),
        ws.a.y,
        ws.b_w.dot(&ws.b),
        ws.n_w.dot(&ws.b),
        ws.b.y,
    ];
    let ae = &cx.o.aero;
    let (kl, kd) = (k_l.re(), cx.k_d.re());
    let re = [proj[0].re(), proj[1].re(), proj[2].re(), proj[3].re(), proj[4].re(), proj[5].re()];
    let m = gt.translational(&cx.moth.strips, re, (kl, kd), &ae.lift, &ae.drag);
    let dp = &proj;
    let k = (k_l, cx.k_d);
    let (nl, r) = ((row::NL, row::NL + 1), (row::R, row::R + 1));
    [
        k_l * sum(m, nl, 0, dp),
        k_l * sum(m, nl, 1, dp),
        k_l * sum(m, nl, 4, dp),
        mixed(m, 0, dp, k),
        mixed(m, 1, dp, k),
        mixed(m, 2, dp, k),
        mixed(m, 4, dp, k),
        mixed(m, 5, dp, k),
        sum(m, r, 0, dp),
        sum(m, r, 1, dp),
        sum(m, r, 7, dp),
    ]
}

/// `k_L S_vL + k_D S_vD` at weight `w`: the projections' part from the mixed rows, the
/// factors' own part from the values.
#[inline(always)]
fn mixed<T: Real>(m: &nalgebra::DMatrix<f64>, w: usize, dp: &[T; 6], (k_l, k_d): (T, T)) -> T {
    let (kl, kd) = (k_l.re(), k_d.re());
    let (svl, svd) = (m[(row::VL, w)], m[(row::VD, w)]);
    T::taylor(kl * svl + kd * svd, &gradient(m, row::V_MIX, w), dp)
        + (k_l - kl) * svl
        + (k_d - kd) * svd
}

/// Profile power per unit `C_D,pro` and the z_b force per unit `C_D,pro` of one sample.
#[inline(always)]
fn profile<T: Real>(cx: &Ctx<T>, ws: &Wing<T>, vi: T, gt: &mut GradTables<'_>) -> (T, T) {
    let g_w = row(&ws.r, 2); // R^T z_b
    let ar = ws.a_full + scale(&g_w, vi);
    let bf = &ws.b_full;
    let m = gt.profile(
        &cx.moth.strips,
        [ar.x.re(), ar.y.re(), ar.z.re()],
        [bf.x.re(), bf.y.re(), bf.z.re()],
    );
    let x = [ar.x, ar.y, ar.z, bf.x, bf.y, bf.z];
    let (p3, q0, q1) =
        (profile_sum(m, 0, 0, &x), profile_sum(m, 4, 0, &x), profile_sum(m, 4, 1, &x));
    let h2 = cx.c.rho; // 2 * (rho / 2)
    (p3 * h2, (q0 * ar.dot(&g_w) + q1 * ws.b_full.dot(&g_w)) * h2)
}

/// A profile sum at weight `w` with its derivatives in `V_r = a + b r` (`x = [a, b]`): rows
/// `|V|^3` (0..4) and `|V|` (4..8) of the profile table; `dS/da` at `w`, `dS/db` at `w + 1`.
#[inline(always)]
fn profile_sum<T: Real>(m: &nalgebra::DMatrix<f64>, row: usize, w: usize, x: &[T; 6]) -> T {
    let g = [
        m[(row + 1, w)],
        m[(row + 2, w)],
        m[(row + 3, w)],
        m[(row + 1, w + 1)],
        m[(row + 2, w + 1)],
        m[(row + 3, w + 1)],
    ];
    T::taylor(m[(row, w)], &g, x)
}

/// One sample's contributions to the means: the wings' (the fast mirror rule, or each wing in
/// its own airflow) and the body's drag.
#[inline(always)]
fn step<T: Real>(cx: &Ctx<T>, i: usize, s: &State<T>, gt: &mut GradTables<'_>) -> Acc<T> {
    let s = moved(&cx.body, s);
    let right = wing_loads(cx, i, &s, 0, gt);
    let mut acc = if cx.body.lateral {
        let left = wing_loads(cx, i, &mirrored(&s), 1, gt);
        let both = |a: V<T>, b: V<T>| unroll(cx.body.sc_roll, &scale(&(a + b), k(0.5)));
        Acc {
            force: both(right.force, mirror_force(&left.force)),
            moment: both(right.moment, mirror_moment(&left.moment)),
            f_inr: both(right.f_inr, mirror_force(&left.f_inr)),
            p_inr: (right.p_inr + left.p_inr) * 0.5,
            pro: (right.pro + left.pro) * 0.5,
            fz: (right.fz + left.fz) * 0.5,
            v_r2: (right.v_r2 + left.v_r2) * 0.5,
            ..right
        }
    } else {
        right // both wings by the mirror rule (wing_loads formed only what survives it)
    };
    let bd = &cx.moth.body;
    let chi_e = power::body_angle_of_attack(s.chi, s.u, s.w);
    let fb = power::body_drag(cx.c.rho, chi_e, bd.length, cx.width, s.u, s.w);
    acc.f_body = V::new(fb[0], fb[1], fb[2]);
    if cx.body.lateral {
        acc.f_body = unroll(cx.body.sc_roll, &acc.f_body);
    }
    acc.p_par = power::parasite_power_of(&fb, s.u, s.w);
    acc
}

/// One wing's loads in b as if both wings saw its airflow (twice the wing's force, moment,
/// inertial force and power; the profile sums are both wings' already); `side` 0 the right
/// wing, 1 the left (as a right wing in the mirrored airflow, [`mirrored`]). The body's drag
/// and parasite power are [`step`]'s.
#[inline(always)]
fn wing_loads<T: Real>(
    cx: &Ctx<T>, i: usize, s: &State<T>, side: usize, gt: &mut GradTables<'_>,
) -> Acc<T> {
    let tab = &cx.moth.strips;
    let bd = &cx.moth.body;
    let ws = wing_state(cx, s);
    let z = zero::<T>();
    let rho = cx.c.rho;
    let ae: &Aero = &cx.o.aero;
    let wagner = &cx.wagner[side];
    let k_l = if wagner.is_empty() { cx.k_l } else { cx.k_l * wagner[i] };
    let t = strip_sums(cx, &ws, k_l, gt);
    let h = 0.5 * rho;
    let (n_w, a, b) = (ws.n_w, ws.a, ws.b);
    let f_tra = comb((&n_w, t[0]), (&a, t[3]), (&b, t[4]), h);
    let r_tra = comb((&n_w, t[1]), (&a, t[4]), (&b, t[5]), h);
    let d_tra = comb((&n_w, t[2]), (&a, t[6]), (&b, t[7]), h);
    let kr = ws.ah1 * (rho * ae.rotational);
    // Every rotational and added-mass strip force is along n: their sums are scalars times n.
    let (mut f_rot, mut r_rot, mut h_rot) = (kr * t[8], kr * t[9], kr * t[10]);
    if ae.rotational_drag != 0.0 {
        let kd = ws.ah1.abs() * ws.ah1 * (-0.5 * rho * ae.rotational_drag);
        f_rot += kd * tab.rdamp[0];
        r_rot += kd * tab.rdamp[1];
        h_rot += kd * tab.rdamp[2];
    }
    let pterm = (s.ddphi * ws.sa + s.dphi * ws.ah1 * ws.ca) * ae.am_translational;
    let qterm = ws.ah2 * ae.am_pitch;
    let m = &tab.am;
    let (k0, k1, kh) = match cx.o.added_mass {
        AddedMassPitch::PotentialFlow => (
            pterm * m.rc2 + qterm * m.hc2,
            pterm * m.r2c2 + qterm * m.hrc2,
            pterm * m.hrc2 + qterm * m.h2c2,
        ),
        AddedMassPitch::AsPrinted => (
            pterm * m.rc2 + qterm * m.c3,
            pterm * m.r2c2 + qterm * m.rc3,
            pterm * m.hrc2 + qterm * m.hc3,
        ),
    };
    let ka = -PI * rho / 4.0;
    let (fn_, rn, hn) = (f_rot + k0 * ka, r_rot + k1 * ka, h_rot + kh * ka);
    // Moments about the COM [25]-[27]: (l1 + r y + d b) x dF, summed.
    let f_n = scale(&n_w, fn_);
    let force = f_tra + f_n;
    let moment = cross(&ws.l1_w, &force)
        + y_cross(&(r_tra + scale(&n_w, rn)))
        + cross(&ws.b_w, &(d_tra + scale(&n_w, hn)));

    // Inertia (crate::inertia): v = Omega x y, a = Omega' x y + Omega x v.
    let v_hat = V::new(-ws.omega.z, z, ws.omega.x);
    let a_hat = V::new(-ws.domega.z, z, ws.domega.x) + cross(&ws.omega, &v_hat);
    let sigma = bd.wing_mass / tab.area;
    let ki = -(sigma * tab.s1) * 2.0;
    // In b: by the mirror rule only x and z of a force and y of a moment survive, so the
    // others are not formed unless the wings see different air.
    let full = cx.body.lateral;
    let y_of = |v: &V<T>| if full { row_dot(&ws.r, 1, v) } else { z };
    let xz_of = |v: &V<T>| if full { (row_dot(&ws.r, 0, v), row_dot(&ws.r, 2, v)) } else { (z, z) };
    let f_inr =
        V::new(row_dot(&ws.r, 0, &a_hat) * ki, y_of(&a_hat) * ki, row_dot(&ws.r, 2, &a_hat) * ki);
    let p_inr = (a_hat.x * v_hat.x + a_hat.y * v_hat.y + a_hat.z * v_hat.z) * (sigma * tab.s2);

    let v_r2 = norm(&(ws.a_full + scale(&ws.b_full, k::<T>(tab.r2))));
    let (mut pro, mut fz) = (z, z);
    if cx.with_power {
        if let Some(vi) = cx.v_ind {
            (pro, fz) = profile(cx, &ws, vi, gt);
        }
    }
    let (mx, mz) = xz_of(&moment);
    Acc {
        force: V::new(
            row_dot(&ws.r, 0, &force) * 2.0,
            y_of(&force) * 2.0,
            row_dot(&ws.r, 2, &force) * 2.0,
        ),
        moment: V::new(mx * 2.0, row_dot(&ws.r, 1, &moment) * 2.0, mz * 2.0),
        f_inr,
        f_body: V::new(z, z, z),
        p_inr: p_inr * 2.0,
        p_par: z,
        pro,
        fz,
        v_r2,
    }
}

/// The Wagner factors at every sample (as [`crate::model`]'s `wagner_factors`, at `T`) of the
/// right wing (`side` 0) or the left (1, in its mirrored airflow).
fn wagner_factors<T: Real>(cx: &Ctx<T>, series: &Series, scale: f64, side: usize) -> Vec<T> {
    let n = series.table.n;
    let tab = &cx.moth.strips;
    let n_hz = T::seed(series.n, &series.dirs.iter().map(|d| d.n).collect::<Vec<_>>());
    let dt = n_hz.recip() * (1.0 / n as f64);
    let semichord = 0.5 * tab.mean_chord();
    let speed: Vec<T> = (0..n)
        .map(|i| {
            let s = moved(&cx.body, &series.state::<T>(i));
            let ws = wing_state(cx, &if side == 0 { s } else { mirrored(&s) });
            norm(&(ws.a_full + ws.b_full * k::<T>(tab.r2)))
        })
        .collect();
    let dphi: Vec<T> = (0..n).map(|i| series.at::<T>(PHI, i).1).collect();
    let rev = |i: usize| (dphi[(i + n - 1) % n].re() > 0.0) != (dphi[i].re() > 0.0);
    let Some(i0) = (0..n).find(|&i| n > 1 && rev(i)) else {
        return vec![k(1.0); n];
    };
    let mut out = vec![k::<T>(1.0); n];
    let mut s = zero::<T>();
    for kk in 0..n {
        let i = (i0 + kk) % n;
        let im = (i + n - 1) % n;
        let stp = (speed[im] + speed[i]) * dt * 0.5;
        if rev(i) {
            let (p, q) = (dphi[im], dphi[i]);
            let f = if p.re() != q.re() {
                let f = p / (p - q);
                if f.re() < 0.0 {
                    zero()
                } else if f.re() > 1.0 {
                    k(1.0)
                } else {
                    f
                }
            } else {
                zero()
            };
            s = (k::<T>(1.0) - f) * stp;
        } else {
            s += stp;
        }
        let x = s * (1.0 / (semichord * scale));
        out[i] = k::<T>(1.0) - (x * -0.0455).exp() * 0.165 - (x * -0.3).exp() * 0.335;
    }
    out
}

/// The means and their derivatives along up to `N` directions (one pass).
#[allow(clippy::too_many_arguments)]
fn pass<const N: usize>(
    moth: &Moth, pt: &Point, dirs: &[Direction], n_samples: usize, c: &Constants, o: &Options,
    with_power: bool, exec: Exec,
) -> Result<Jacobian, ModelError> {
    type D<const N: usize> = DualSVec64<N>;
    let seed = |re: f64, f: &dyn Fn(&Direction) -> f64| -> D<N> {
        D::<N>::seed(re, &dirs.iter().map(f).collect::<Vec<_>>())
    };
    let series = Series::new(pt.coeffs, pt.n, dirs, n_samples);
    let beta_r = seed(pt.beta_r, &|d| d.beta_r);
    let (k_l, k_d) = (seed(pt.k_l, &|d| d.k_l), seed(pt.k_d, &|d| d.k_d));
    let body = BodyT::seed(&pt.body, dirs);
    let means = evaluate(moth, &series, beta_r, k_l, k_d, body, c, o, with_power, exec)?;
    let mut out = Jacobian { value: means.map(|x| x.re), d: vec![[0.0; N_OUT]; dirs.len()] };
    for (q, x) in means.iter().enumerate() {
        let e = x.eps.unwrap_generic(nalgebra::Const::<N>, nalgebra::U1);
        for j in 0..dirs.len() {
            out.d[j][q] = if x.re.is_finite() { e[j] } else { f64::NAN };
        }
    }
    Ok(out)
}

/// The sums of the samples in `range` (one chunk of the means), every step inlined.
#[inline(always)]
fn chunk<T: Real>(cx: &Ctx<T>, series: &Series, range: std::ops::Range<usize>) -> Acc<T> {
    let mut gt = GradTables::new(cx.grad_weights);
    let mut acc = Acc::zero();
    for i in range {
        acc = acc.add(&step(cx, i, &series.state::<T>(i), &mut gt));
    }
    acc
}

/// [`chunk`] compiled for the vector level `level` ([`crate::simd::run`]): the dual numbers'
/// arithmetic on 4- or 8-lane registers instead of the baseline's 2. The compiler does not
/// fuse multiplies and adds on its own, so every version computes the same bits (tested).
fn chunk_sums<T: Real>(
    level: crate::simd::Level, cx: &Ctx<T>, series: &Series, range: std::ops::Range<usize>,
) -> Acc<T> {
    crate::simd::run_kernel(level, Chunk { cx, series, range })
}

/// [`chunk`]'s arguments, as the work [`crate::simd::run_kernel`] compiles per level.
struct Chunk<'a, 'b, T> {
    cx: &'a Ctx<'b, T>,
    series: &'a Series<'b>,
    range: std::ops::Range<usize>,
}

impl<T: Real> crate::simd::Kernel for Chunk<'_, '_, T> {
    type Out = Acc<T>;
    #[inline(always)]
    fn run(self) -> Acc<T> {
        chunk(self.cx, self.series, self.range)
    }
}

/// The generic evaluation: the [`OUTPUTS`] at `T`.
#[allow(clippy::too_many_arguments)]
fn evaluate<T: Real>(
    moth: &Moth, series: &Series, beta_r: T, k_l: T, k_d: T, body: BodyT<T>, c: &Constants,
    o: &Options, with_power: bool, exec: Exec,
) -> Result<[T; N_OUT], ModelError> {
    let bd = &moth.body;
    let n = series.table.n;
    let (um, wm) = (series.mean::<T>(U), series.mean::<T>(W));
    let body_speed = (um * um + wm * wm + body.v * body.v).sqrt();
    let phi_pp = phi_pp::<T>(series);
    let beta_mean = series.mean::<T>(BETA);
    let weight = bd.mass * c.g;
    let v_ind = power::induced_speed_hover(weight, c.rho, phi_pp, moth.strips.length, beta_mean)
        .map(|v0| power::induced_speed(v0, c.k_induced, body_speed));
    let weights = GradWeights::new(&moth.strips);
    let mut cx = Ctx::new(moth, &weights, c, o, beta_r, (k_l, k_d), body, v_ind, with_power);
    if let Some(scale) = o.aero.wagner {
        cx.wagner[0] = wagner_factors(&cx, series, scale, 0);
        if cx.body.lateral {
            cx.wagner[1] = wagner_factors(&cx, series, scale, 1);
        }
    }
    // Fixed chunks of samples, summed in order: the same bits on any number of threads, and
    // on the calling thread alone.
    let cxr = &cx;
    let chunk = n.div_ceil(CHUNKS);
    let part = |c: usize| chunk_sums(exec.level, cxr, series, c * chunk..((c + 1) * chunk).min(n));
    let parts: Vec<Acc<T>> = if exec.parallel {
        (0..n.div_ceil(chunk)).into_par_iter().map(part).collect()
    } else {
        (0..n.div_ceil(chunk)).map(part).collect()
    };
    let acc = parts.iter().fold(Acc::zero(), |a, b| a.add(b));
    let inv = 1.0 / n as f64;
    let v_mean_r2 = acc.v_r2 * inv;
    let reynolds = v_mean_r2 * (c.rho * moth.strips.mean_chord() / c.mu);
    let nan = k::<T>(f64::NAN);
    let (mut p_pro, mut p_ind, mut p_tot) = (nan, nan, nan);
    let p_par = acc.p_par * inv;
    if let (Some(vi), true, true) = (v_ind, reynolds.re() > 0.0, with_power) {
        let cd_pro = power::cd_profile(reynolds);
        p_pro = cd_pro * acc.pro * inv;
        let f_up_pro = -(cd_pro * acc.fz * inv);
        p_ind = vi * (-f_up_pro + weight);
        p_tot = p_ind + p_pro + p_par;
    }
    let ki = k::<T>(inv);
    let (f, m, fi, fb) = (acc.force * ki, acc.moment * ki, acc.f_inr * ki, acc.f_body * ki);
    let out = [
        f.x,
        f.y,
        f.z,
        m.x,
        m.y,
        m.z,
        fi.x,
        fi.y,
        fi.z,
        fb.x,
        fb.y,
        fb.z,
        acc.p_inr * inv,
        p_pro,
        p_ind,
        p_par,
        p_tot,
    ];
    if !out[..13].iter().all(|x| x.re().is_finite()) {
        bail!("the model produced a non-finite mean force or moment; check the inputs' magnitudes");
    }
    Ok(out)
}

/// The [`OUTPUTS`] and their derivatives along `dirs` at `pt`, sampled at `n_samples` phases.
///
/// Checks the inputs as [`crate::batch::evaluate_batch`] does, before any work. `parallel`:
/// the chunks of samples on rayon's pool, or all on the calling thread (no cross-thread
/// latency: for a caller that already keeps the cores busy, or calls many small Jacobians
/// with other work between them); the result is the same to the bit.
#[allow(clippy::too_many_arguments)]
pub fn jacobian(
    moth: &Moth, pt: &Point, dirs: &[Direction], n_samples: usize, c: &Constants, o: &Options,
    with_power: bool, parallel: bool,
) -> Result<Jacobian, ModelError> {
    jacobian_with(
        moth,
        pt,
        dirs,
        n_samples,
        c,
        o,
        with_power,
        Exec { parallel, level: crate::simd::active() },
    )
}

/// How an evaluation runs: on rayon's pool or the calling thread, and the vector instruction
/// set of the per-sample work ([`crate::simd::Level`]). The result does not
/// depend on either.
#[derive(Debug, Clone, Copy)]
struct Exec {
    parallel: bool,
    level: crate::simd::Level,
}

#[allow(clippy::too_many_arguments)]
fn jacobian_with(
    moth: &Moth, pt: &Point, dirs: &[Direction], n_samples: usize, c: &Constants, o: &Options,
    with_power: bool, exec: Exec,
) -> Result<Jacobian, ModelError> {
    crate::limits::check_n_samples(n_samples)?;
    check_fourier(&pt.coeffs, pt.n, pt.beta_r)?;
    check_scalar("k_L", pt.k_l, false)?;
    check_scalar("k_D", pt.k_d, false)?;
    pt.body.check()?;
    c.check()?;
    o.aero.check()?;
    if dirs.is_empty() {
        bail!("no directions to differentiate along");
    }
    for (j, d) in dirs.iter().enumerate() {
        let [dv, dp, dq, dr, droll] = d.body.to_array();
        let scalars = [d.n, d.beta_r, d.k_l, d.k_d, dv, dp, dq, dr, droll];
        if let Some(x) = d.coeffs.iter().flatten().chain(scalars.iter()).find(|x| !x.is_finite()) {
            bail!("direction {j}: a non-finite component ({x})");
        }
    }
    let mut out = Jacobian { value: [0.0; N_OUT], d: Vec::with_capacity(dirs.len()) };
    for chunk in dirs.chunks(MAX_DIRECTIONS) {
        let j = match chunk.len() {
            0..=4 => pass::<4>(moth, pt, chunk, n_samples, c, o, with_power, exec)?,
            5..=8 => pass::<8>(moth, pt, chunk, n_samples, c, o, with_power, exec)?,
            9..=12 => pass::<12>(moth, pt, chunk, n_samples, c, o, with_power, exec)?,
            _ => pass::<16>(moth, pt, chunk, n_samples, c, o, with_power, exec)?,
        };
        out.value = j.value;
        out.d.extend(j.d);
    }
    Ok(out)
}

/// The [`OUTPUTS`] at `pt` from the generic evaluation on `f64` (no derivatives): an
/// evaluation independent of [`crate::model::run`], for tests.
pub fn values(
    moth: &Moth, pt: &Point, n_samples: usize, c: &Constants, o: &Options, with_power: bool,
) -> Result<[f64; N_OUT], ModelError> {
    let series = Series::new(pt.coeffs, pt.n, &[], n_samples);
    evaluate(
        moth,
        &series,
        pt.beta_r,
        pt.k_l,
        pt.k_d,
        BodyT::seed(&pt.body, &[]),
        c,
        o,
        with_power,
        Exec { parallel: true, level: crate::simd::active() },
    )
}

#[cfg(test)]
mod body_tests;
#[cfg(test)]
mod tests;
