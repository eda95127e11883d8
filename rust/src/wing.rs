//! One wing at one sample, written once for every scalar type (`f64` in the kernel's sample
//! loop and per-sample outputs, dual numbers in [`crate::tangent`]'s exact derivatives):
//!
//! - [`geom`]: the wing frame's rows, angular velocity and acceleration, the hinge, the
//!   relative airflow `V = A + B r` and the pitching rate (docs/model.md sections 2-3, 12);
//! - [`loads`]: the strip sums (however they were taken: the kernel's vector loop, or the
//!   gradient tables of [`crate::aero_grad`]) combined into the wing's translational,
//!   rotational, added-mass and inertial loads, its moments about the COM and its profile
//!   power (sections 4-7).
//!
//! Between the two the strip sums of [`Geom::a`], [`Geom::b_full`] and the plate are taken,
//! behind [`StripSums`]: the general polars' strip loop on `f64` (`model::sample`'s
//! `PolarSums`) and the gradient tables on dual numbers (`tangent`'s `GradSums`); [`sample`]
//! runs the three for one wing. The kernel's fast path takes the sums of a block of samples at
//! once, one a vector lane ([`crate::aero::strip_sums_lanes`]), between [`geom`] and [`loads`]
//! run over the block. After them the caller turns the wing-frame loads into the body frame (by
//! the mirror rule, or with each wing in its own airflow). Branch-free on `f64` (the options' choices are selects
//! and `lateral` a constant the kernel passes as `false`), so that a loop over samples of
//! either vectorises.

use crate::aero::{added_mass_from, AddedMassPitch, Aero};
use crate::kinematics::State;
use crate::real::Real;
use crate::strips::StripTable;
use crate::vec3::{add, cross, dot, neg, scale, scale_f, sub, y_cross, zero, V};
use std::f64::consts::PI;

/// The sines and cosines of a sample's angles: `[sin chi, cos chi, sin beta, cos beta,
/// sin phi, cos phi, sin theta, cos theta, sin alpha, cos alpha]`.
pub const N_TRIG: usize = 10;

/// The sines and cosines of `s`'s angles, in the order of [`N_TRIG`].
#[inline(always)]
pub fn trig<T: Real>(s: &State<T>) -> [T; N_TRIG] {
    let [(a, b), (c, d), (e, f), (g, h), (i, j)] =
        [s.chi, s.beta, s.phi, s.theta, s.alpha].map(|x| x.sin_cos());
    [a, b, c, d, e, f, g, h, i, j]
}

/// What [`geom`] needs of the moth and the options.
#[derive(Debug, Clone, Copy)]
pub struct GeomK<T> {
    /// The hinge from the COM in the body-long frame, `(x_l, z_l)` (m).
    pub hinge_x: f64,
    pub hinge_z: f64,
    /// `(sin beta_r, cos beta_r)`.
    pub sc_br: (T, T),
    /// The spanwise flow left out of the forces ([`crate::model::Spanwise::Removed`]).
    pub span_removed: bool,
    /// The pitching rate as `alpha' - beta'` ([`crate::model::PitchRate::Planar`]).
    pub planar: bool,
}

/// The frame, motion and airflow of one wing at one sample, in the wing frame `w`.
#[derive(Debug, Clone, Copy)]
pub struct Geom<T> {
    /// Rows of `R_w^b`: a body-frame vector `v` is `v.x r0 + v.y r1 + v.z r2` in `w`, and a
    /// wing-frame vector `f` is `(r0 . f, r1 . f, r2 . f)` in `b`.
    pub r0: V<T>,
    pub r1: V<T>,
    pub r2: V<T>,
    /// Angular velocity of the wing frame relative to the air's, and its time derivative.
    pub omega: V<T>,
    pub domega: V<T>,
    /// The hinge from the COM.
    pub l1_w: V<T>,
    /// The airflow `V = A + B r`: `A` in full, and as the forces see it (spanwise switch);
    /// `B = -(Omega x y)`, whose spanwise component is 0.
    pub a_full: V<T>,
    pub a: V<T>,
    pub b_full: V<T>,
    /// `sin alpha`, `cos alpha`, the plate's normal `n = (-sin, 0, -cos)` and chord direction
    /// `b = (cos, 0, -sin)` ([`crate::aero::Plate`]).
    pub sa: T,
    pub ca: T,
    pub n_w: V<T>,
    pub b_w: V<T>,
    /// The pitching rate and its derivative.
    pub ah1: T,
    pub ah2: T,
}

impl Geom<f64> {
    /// The plate of [`crate::aero`]'s strip loops.
    #[inline(always)]
    pub fn plate(&self) -> crate::aero::Plate {
        crate::aero::Plate { bx: self.ca, bz: -self.sa, nx: -self.sa, nz: -self.ca }
    }

    /// `R_w^b` as a matrix.
    pub fn r(&self) -> crate::frames::M3 {
        crate::frames::M3::from_rows(&[
            self.r0.transpose(),
            self.r1.transpose(),
            self.r2.transpose(),
        ])
    }
}

/// The [`Geom`] of one sample: `s` its state, `tr` its angles' sines and cosines ([`trig`]),
/// `lateral` whether `s`'s side-slip `v`, roll and yaw rates `p`, `r` and `r'` are to be
/// added (the kernel's symmetric samples pass `false`, and those terms are compiled out).
///
/// `R_w^b = Rx(beta_r) M`, `M = Ry(-beta) Rz(phi) Rx(theta)`, written with `M`'s rows `m0, m1,
/// m2` (28 products instead of the 81 of three general 3x3 products). The stroke plane's
/// rotation `-beta'` is about `Rx(beta_r) y`, which is `M^T y = m1` in `w`.
#[inline(always)]
pub fn geom<T: Real>(k: &GeomK<T>, s: &State<T>, tr: &[T; N_TRIG], lateral: bool) -> Geom<T> {
    let [sch, cch, sb, cb, sph, cph, sth, cth, sal, cal] = *tr;
    let (spct, spst) = (sph * cth, sph * sth);
    let m0 = V::new(cb * cph, -(cb * spct) - sb * sth, cb * spst - sb * cth);
    let m1 = V::new(sph, cph * cth, -(cph * sth));
    let m2 = V::new(sb * cph, cb * sth - sb * spct, sb * spst + cb * cth);
    let (sbr, cbr) = k.sc_br;
    let (r0, r1, r2) =
        (m0, sub(&scale(&m1, cbr), &scale(&m2, sbr)), add(&scale(&m1, sbr), &scale(&m2, cbr)));

    // Angular velocity of the wing frame relative to b, in w: the stroke plane's, plus sweep
    // and deviation; and its derivative.
    let om_a = scale(&m1, -s.dbeta);
    let mut omega = add(&om_a, &V::new(s.dtheta, s.dphi * sth, s.dphi * cth));
    let dom_b = V::new(
        s.ddtheta,
        s.ddphi * sth + s.dphi * s.dtheta * cth,
        s.ddphi * cth - s.dphi * s.dtheta * sth,
    );
    let mut domega = add(&sub(&scale(&m1, -s.ddbeta), &cross(&omega, &om_a)), &dom_b);

    // Relative airflow V = A + B r in w [2]; the hinge l1 = Ry(chi) (x_l, 0, z_l) from the COM.
    let (l1x, l1z) = (cch * k.hinge_x + sch * k.hinge_z, cch * k.hinge_z - sch * k.hinge_x);
    let l1_w = add(&scale(&r0, l1x), &scale(&r2, l1z));
    let mut vb_w = add(&scale(&r0, s.u), &scale(&r2, s.w));
    let mut omb_w = scale(&r1, s.dchi);
    if lateral {
        // The side-slip; the roll and yaw rates (fixed in b, turning in w) move the hinge and
        // the span, and turn the wing with the body (tangent::body::moved has put them in s).
        let om_pr = add(&scale(&r0, s.p), &scale(&r2, s.r));
        vb_w = add(&vb_w, &scale(&r1, s.v));
        omb_w = add(&omb_w, &om_pr);
        domega = sub(&add(&domega, &scale(&r2, s.dr)), &cross(&omega, &om_pr));
        omega = add(&omega, &om_pr);
    }
    let a_full = neg(&add(&vb_w, &cross(&omb_w, &l1_w)));
    let b_full = V::new(omega.z, zero(), -omega.x); // -(Omega x y)
    let a = if k.span_removed { V::new(a_full.x, zero(), a_full.z) } else { a_full };
    let n_w = V::new(-sal, zero(), -cal);
    let b_w = V::new(cal, zero(), -sal);
    let ah1 = if k.planar { s.dalpha - s.dbeta } else { s.dalpha + omega.y };
    let ah2 = if k.planar { s.ddalpha - s.ddbeta } else { s.ddalpha + domega.y };
    Geom {
        r0,
        r1,
        r2,
        omega,
        domega,
        l1_w,
        a_full,
        a,
        b_full,
        sa: sal,
        ca: cal,
        n_w,
        b_w,
        ah1,
        ah2,
    }
}

/// The profile flow `A_r = A + V_ind z_b` [32]-[35] (`z_b = r2` in w).
#[inline(always)]
pub fn profile_flow<T: Real>(g: &Geom<T>, v_ind: T) -> V<T> {
    add(&g.a_full, &scale(&g.r2, v_ind))
}

/// The added-mass force's factor `-pi rho / 4` [15]-[16] (along `-n`, times the strip sums of
/// [`crate::aero::added_mass_sums`]).
#[inline(always)]
pub fn added_mass_scale(rho: f64) -> f64 {
    -PI * rho / 4.0
}

/// What [`loads`] needs of the moth, the options and the constants.
#[derive(Debug, Clone, Copy)]
pub struct LoadK {
    pub rho: f64,
    /// `C_R` and the rotational damping's coefficient (Whitney & Wood 2010).
    pub rotational: f64,
    pub rotational_drag: f64,
    /// The strip table's damping moments ([`crate::strips::StripTable::rdamp`]).
    pub rdamp: [f64; 3],
    /// The added-mass moments of the options' form ([`crate::aero::added_mass_moments`]).
    pub am: [f64; 6],
    pub am_translational: f64,
    pub am_pitch: f64,
    /// One wing's mass, the wing's area and its first and second moments of area.
    pub wing_mass: f64,
    pub area: f64,
    pub s1: f64,
    pub s2: f64,
    /// The radius of the second moment of area (where `|V|` is reported).
    pub r2: f64,
}

impl LoadK {
    /// The constants of `tab`'s wing (one wing's mass `wing_mass`) with the coefficients `ae`,
    /// the added mass's form `form`, in air of density `rho`.
    pub fn new(
        tab: &StripTable, ae: &Aero, form: AddedMassPitch, wing_mass: f64, rho: f64,
    ) -> Self {
        LoadK {
            rho,
            rotational: ae.rotational,
            rotational_drag: ae.rotational_drag,
            rdamp: tab.rdamp,
            am: crate::aero::added_mass_moments(tab, form),
            am_translational: ae.am_translational,
            am_pitch: ae.am_pitch,
            wing_mass,
            area: tab.area,
            s1: tab.s1,
            s2: tab.s2,
            r2: tab.r2,
        }
    }
}

/// The strip sums of one sample, in the order [`loads`] reads them: the translational
/// `[tn0, tn1, tnd, tv0, tv1, tv2, tvd, tvrd]` ([`crate::aero::Sums`]), the rotational `[rot0,
/// rot1, roth]` (both with `k_L` and the Wagner factor applied), and the profile `[|V|^3 c dr,
/// |V| c dr, |V| c r dr]` of the profile flow (both wings: zeros where not taken).
pub const N_SUMS: usize = 14;

/// One wing's loads at one sample, in `w` (the caller turns them into `b`).
#[derive(Debug, Clone, Copy)]
pub struct Loads<T> {
    /// The translational, rotational (damping included) and added-mass forces, and their
    /// moments about the COM.
    pub f: [V<T>; 3],
    pub m: [V<T>; 3],
    /// The inertial force of the wing's mass (`-sigma s1 a_hat`) and the power supplied to it.
    pub f_inr: V<T>,
    pub p_inr: T,
    /// The full airflow at `r2`.
    pub v2: V<T>,
    /// Profile power per unit `C_D,pro` and the z_b force per unit `C_D,pro`, both wings.
    pub p_pro_unit: T,
    pub f_pro_z_unit: T,
}

/// The loads of one wing from its [`Geom`] `g` and strip sums `sm` ([`N_SUMS`]); `v_ind` the
/// induced speed of the profile flow (unused where `profile` is false).
#[inline(always)]
pub fn loads<T: Real>(
    k: &LoadK, s: &State<T>, g: &Geom<T>, sm: &[T; N_SUMS], v_ind: T, profile: bool,
) -> Loads<T> {
    let [tn0, tn1, tnd, tv0, tv1, tv2, tvd, tvrd, rot0, rot1, roth, pro0, pro1, pro2] = *sm;
    let (n_w, a, b, ah1, ah2) = (g.n_w, g.a, g.b_full, g.ah1, g.ah2);
    let rho = k.rho;
    let h = 0.5 * rho;
    let lin = |x: T, y: T, z: T| {
        V::new(
            (n_w.x * x + a.x * y + b.x * z) * h,
            (a.y * y + b.y * z) * h,
            (n_w.z * x + a.z * y + b.z * z) * h,
        )
    };
    // Translational and rotational [5]-[14].
    let f_tra = lin(tn0, tv0, tv1);
    let r_tra = lin(tn1, tv1, tv2);
    let d_tra = lin(tnd, tvd, tvrd);
    let kr = ah1 * (rho * k.rotational);
    // Rotational damping (Whitney & Wood 2010), part of the rotational component; every
    // rotational and added-mass strip force is along n, so their sums are scalars times n.
    let kd = ah1.abs() * ah1 * (-0.5 * rho * k.rotational_drag);
    let damped = k.rotational_drag != 0.0;
    let damp = |v: T, i: usize| if damped { v + kd * k.rdamp[i] } else { v };
    let (rot_f, rot_r, rot_h) = (damp(kr * rot0, 0), damp(kr * rot1, 1), damp(kr * roth, 2));
    // Added mass [15]-[16].
    let pterm = (s.ddphi * g.sa + s.dphi * ah1 * g.ca) * k.am_translational;
    let qterm = ah2 * k.am_pitch;
    let (k0, k1, kh) = added_mass_from(&k.am, pterm, qterm);
    let ka = added_mass_scale(rho);
    let (adm_f, adm_r, adm_h) = (k0 * ka, k1 * ka, kh * ka);
    // Moments about the COM [25]-[27]: (l1 + r y + d b) x dF, summed.
    let mom = |f: &V<T>, rf: &V<T>, df: &V<T>| {
        add(&add(&cross(&g.l1_w, f), &y_cross(rf)), &cross(&g.b_w, df))
    };
    let along_n = |f: T, r: T, d: T| {
        let (f, r, d) = (scale(&n_w, f), scale(&n_w, r), scale(&n_w, d));
        (f, mom(&f, &r, &d))
    };
    let (f_rot, m_rot) = along_n(rot_f, rot_r, rot_h);
    let (f_adm, m_adm) = along_n(adm_f, adm_r, adm_h);
    let m_tra = mom(&f_tra, &r_tra, &d_tra);

    // Inertia (crate::inertia): v = Omega x y, a = Omega' x y + Omega x v.
    let (om, dom) = (&g.omega, &g.domega);
    let v_hat = V::new(-om.z, zero(), om.x);
    let a_hat = add(&V::new(-dom.z, zero(), dom.x), &cross(om, &v_hat));
    let sigma = k.wing_mass / k.area;
    let f_inr = scale_f(&a_hat, -(sigma * k.s1));
    let p_inr = dot(&a_hat, &v_hat) * (sigma * k.s2);

    // Profile power per unit C_D,pro [32]-[35].
    let (p_pro_unit, f_pro_z_unit) = if profile {
        let ar = profile_flow(g, v_ind);
        (pro0 * rho, (pro1 * dot(&ar, &g.r2) + pro2 * dot(&b, &g.r2)) * rho)
    } else {
        (zero(), zero())
    };
    Loads {
        f: [f_tra, f_rot, f_adm],
        m: [m_tra, m_rot, m_adm],
        f_inr,
        p_inr,
        v2: add(&g.a_full, &scale_f(&b, k.r2)),
        p_pro_unit,
        f_pro_z_unit,
    }
}

/// The strip sums of one sample ([`N_SUMS`]), however they are taken.
pub trait StripSums<T> {
    /// The sums of the wing in `g` at lift factor `k_l` (`k_L` times the sample's Wagner
    /// factor); the profile sums of the flow [`profile_flow`]`(g, v_ind)` where `profile`,
    /// else zeros.
    fn sums(&mut self, g: &Geom<T>, k_l: T, v_ind: T, profile: bool) -> [T; N_SUMS];
}

/// One wing at one sample: its [`geom`], the strip sums `strips` take of it, and its [`loads`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn sample<T: Real>(
    gk: &GeomK<T>, lk: &LoadK, s: &State<T>, lateral: bool, k_l: T, v_ind: T, profile: bool,
    strips: &mut impl StripSums<T>,
) -> (Geom<T>, Loads<T>) {
    let g = geom(gk, s, &trig(s), lateral);
    let sm = strips.sums(&g, k_l, v_ind, profile);
    let w = loads(lk, s, &g, &sm, v_ind, profile);
    (g, w)
}
