//! Exact derivatives of the wingstroke means (docs/model.md section 11): forward mode.
//!
//! The evaluation runs on `num_dual`'s vector dual numbers through the same per-sample physics
//! as the kernel ([`crate::wing::geom`] and [`crate::wing::loads`], generic over the scalar):
//! each input (the Fourier coefficients, `n`, `beta_r`, `k_L`, `k_D`, the body's motion)
//! carries its derivative along up to [`MAX_DIRECTIONS`] directions at once, and every output
//! carries its derivative along the same directions. What is this module's own: seeding the
//! directions ([`series`]), the body's lateral motion and the left wing's mirrored airflow
//! ([`body`]), the strip sums, and chunking the samples. The strip sums, which dominate the
//! cost, are not run on dual numbers: their derivatives with respect to the six flow
//! projections come from [`crate::aero_grad`] (one matrix product per time step) and enter the
//! dual numbers by the chain rule.
//!
//! Instantiated on `f64`, the same code is an evaluation of the model whose strip sums come
//! from the gradient tables: the tests check it against the kernel's means, and the
//! derivatives against central differences of the kernel.

use crate::aero_grad::{row, GradTables, GradWeights, TIMES_R};
use crate::bail;
use crate::error::{check_scalar, ModelError};
use crate::kinematics::{
    check_fourier, extrema, Coeffs, PhaseTable, State, BETA, ORDER, PHI, U, W,
};
use crate::model::{Constants, Moth, Options, PitchRate, Spanwise};
use crate::power;
use num_dual::DualSVec64;
use rayon::prelude::*;
use std::f64::consts::PI;

pub use crate::real::Real;
use crate::vec3::{dot, k, norm, scale, zero, V};
use crate::wing::{self, Geom, GeomK, LoadK, StripSums};
pub use body::Body;
use body::{mirror_force, mirror_moment, mirrored, moved, unroll, BodyT};
pub use samples::{sample_loads, SampleLoads};
use series::{phi_pp, Series};

mod body;
mod samples;
mod series;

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
    /// The constants of [`wing::geom`] and [`wing::loads`].
    geom: GeomK<T>,
    load: LoadK,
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
            geom: GeomK {
                hinge_x: bd.hinge_x,
                hinge_z: bd.hinge_z,
                sc_br,
                span_removed: o.spanwise == Spanwise::Removed,
                planar: o.pitch_rate == PitchRate::Planar,
            },
            load: LoadK::new(&moth.strips, &o.aero, o.added_mass, bd.wing_mass, c.rho),
            wagner: [Vec::new(), Vec::new()],
            body,
            grad_weights,
        }
    }
}

/// The wing's frame, motion and airflow at one sample ([`wing::geom`]; with the body's lateral
/// motion when the evaluation has any).
#[inline(always)]
fn wing_state<T: Real>(cx: &Ctx<T>, s: &State<T>) -> Geom<T> {
    wing::geom(&cx.geom, s, &wing::trig(s), cx.body.lateral)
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
fn strip_sums<T: Real>(cx: &Ctx<T>, ws: &Geom<T>, k_l: T, gt: &mut GradTables<'_>) -> [T; 11] {
    let proj = [
        ws.b_w.dot(&ws.a),
        ws.n_w.dot(&ws.a),
        ws.a.y,
        ws.b_w.dot(&ws.b_full),
        ws.n_w.dot(&ws.b_full),
        ws.b_full.y,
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

/// The profile sums of one sample ([`wing::N_SUMS`]' last three) from the profile gradient
/// table: `|V_r|^3 c dr`, `|V_r| c dr` and `|V_r| c r dr` with their derivatives in `V_r`.
#[inline(always)]
fn profile_sums<T: Real>(cx: &Ctx<T>, ws: &Geom<T>, vi: T, gt: &mut GradTables<'_>) -> [T; 3] {
    let ar = wing::profile_flow(ws, vi);
    let bf = &ws.b_full;
    let m = gt.profile(
        &cx.moth.strips,
        [ar.x.re(), ar.y.re(), ar.z.re()],
        [bf.x.re(), bf.y.re(), bf.z.re()],
    );
    let x = [ar.x, ar.y, ar.z, bf.x, bf.y, bf.z];
    [profile_sum(m, 0, 0, &x), profile_sum(m, 4, 0, &x), profile_sum(m, 4, 1, &x)]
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

/// The strip sums of one sample at `T` from the gradient tables ([`strip_sums`],
/// [`profile_sums`]): their values at the real point, their derivatives by the chain rule.
struct GradSums<'c, 'a, 'g, T> {
    cx: &'c Ctx<'a, T>,
    gt: &'c mut GradTables<'g>,
}

impl<T: Real> StripSums<T> for GradSums<'_, '_, '_, T> {
    #[inline(always)]
    fn sums(&mut self, g: &Geom<T>, k_l: T, v_ind: T, profile: bool) -> [T; wing::N_SUMS] {
        let t = strip_sums(self.cx, g, k_l, self.gt);
        let z = zero::<T>();
        let p = if profile { profile_sums(self.cx, g, v_ind, self.gt) } else { [z, z, z] };
        [t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[8], t[9], t[10], p[0], p[1], p[2]]
    }
}

/// One wing's loads in b as if both wings saw its airflow (twice the wing's force, moment,
/// inertial force and power; the profile sums are both wings' already); `side` 0 the right
/// wing, 1 the left (as a right wing in the mirrored airflow, [`mirrored`]). The body's drag
/// and parasite power are [`step`]'s.
#[inline(always)]
fn wing_loads<T: Real>(
    cx: &Ctx<T>, i: usize, s: &State<T>, side: usize, gt: &mut GradTables<'_>,
) -> Acc<T> {
    let z = zero::<T>();
    let wagner = &cx.wagner[side];
    let k_l = if wagner.is_empty() { cx.k_l } else { cx.k_l * wagner[i] };
    let (vi, profile) = (cx.v_ind.unwrap_or(z), cx.with_power && cx.v_ind.is_some());
    let mut strips = GradSums { cx, gt };
    let (ws, w) =
        wing::sample(&cx.geom, &cx.load, s, cx.body.lateral, k_l, vi, profile, &mut strips);
    let force = w.f[0] + w.f[1] + w.f[2];
    let moment = w.m[0] + w.m[1] + w.m[2];
    // In b: by the mirror rule only x and z of a force and y of a moment survive, so the
    // others are not formed unless the wings see different air.
    // (r0 . v, r1 . v, r2 . v): a wing-frame vector in b (twice: both wings)
    let full = cx.body.lateral;
    let on = |row: &V<T>, v: &V<T>| dot(row, v) * 2.0;
    let y_of = |v: &V<T>| if full { on(&ws.r1, v) } else { z };
    let xz_of = |v: &V<T>| V::new(on(&ws.r0, v), y_of(v), on(&ws.r2, v));
    let (mx, mz) = if full { (on(&ws.r0, &moment), on(&ws.r2, &moment)) } else { (z, z) };
    Acc {
        force: xz_of(&force),
        moment: V::new(mx, on(&ws.r1, &moment), mz),
        f_inr: xz_of(&w.f_inr),
        f_body: V::new(z, z, z),
        p_inr: w.p_inr * 2.0,
        p_par: z,
        pro: w.p_pro_unit,
        fz: w.f_pro_z_unit,
        v_r2: norm(&w.v2),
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
            norm(&(ws.a_full + crate::vec3::scale_f(&ws.b_full, tab.r2)))
        })
        .collect();
    let dphi: Vec<T> = (0..n).map(|i| series.at::<T>(PHI, i).1).collect();
    match crate::model::wagner_distances_of(&speed, &dphi, dt, semichord) {
        Some(x) => x.into_iter().map(|xi| crate::model::wagner_jones(xi * (1.0 / scale))).collect(),
        None => vec![k(1.0); n],
    }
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
    let re_per_speed = c.rho * moth.strips.mean_chord() / c.mu;
    let nan = k::<T>(f64::NAN);
    let p_par = acc.p_par * inv;
    let powers = match (v_ind, with_power) {
        (Some(vi), true) => power::stroke_power(
            v_mean_r2,
            acc.pro * inv,
            acc.fz * inv,
            p_par,
            vi,
            weight,
            re_per_speed,
        ),
        _ => None,
    };
    let [p_pro, p_ind, p_tot] = match powers {
        Some([_, _, pp, _, pi, pt]) => [pp, pi, pt],
        None => [nan; 3],
    };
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
