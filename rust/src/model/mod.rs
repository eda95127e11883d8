//! One evaluation of the blade-element model over a wingstroke (docs/model.md sections 4-8).
//!
//! Only the right wing is computed; both-wing totals follow from the mirror rule
//! ([`crate::frames::both_wings_force`]). Everything returned is for both wings, in the
//! body-attached frame (x forward, z down), SI units.

use crate::aero::{self, AddedMassPitch, Aero};
use crate::bail;
use crate::error::{check_scalar, ModelError};
use crate::frames::{both_wings_force, both_wings_moment, V3};
use crate::kinematics::{State, States, ALPHA, BETA, CHI, N_VARS, PHI, THETA, U, W};
use crate::power;
use crate::strips::StripTable;

/// Masses (kg), body length (m) and hinge position relative to the COM in the body-long
/// frame, `(x_l, z_l)` (m).
#[derive(Debug, Clone, Copy)]
pub struct BodyParams {
    pub mass: f64,
    pub wing_mass: f64,
    pub length: f64,
    pub hinge_x: f64,
    pub hinge_z: f64,
}

/// Air and body constants (SI units).
#[derive(Debug, Clone, Copy)]
pub struct Constants {
    pub rho: f64,
    pub mu: f64,
    pub g: f64,
    pub rho_body: f64,
    pub k_induced: f64,
}

/// The project's defaults, defined here only (Python's `mothbem.conventions.constants` reads
/// them as `_core.DEFAULT_CONSTANTS`): air at 25 deg C (SI section K.1), g, body density "equal
/// to water" [47], induced-power factor k [38].
impl Default for Constants {
    fn default() -> Self {
        Constants { rho: 1.184, mu: 1.849e-5, g: 9.81, rho_body: 1000.0, k_induced: 1.2 }
    }
}

/// Pitching rate used by the rotational and added-mass forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PitchRate {
    /// `alpha' - beta'`, the SI's planar rate [13].
    Planar,
    /// `alpha' + Omega . yhat`: the rate at which the chord turns about the span axis.
    Exact,
}

/// Whether the spanwise component of the airflow enters the aerodynamic forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spanwise {
    Kept,
    Removed,
}

/// The three model switches of docs/model.md section 4, and the coefficient set (section 4.8).
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub added_mass: AddedMassPitch,
    pub pitch_rate: PitchRate,
    pub spanwise: Spanwise,
    pub aero: Aero,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            added_mass: AddedMassPitch::PotentialFlow,
            pitch_rate: PitchRate::Planar,
            spanwise: Spanwise::Kept,
            aero: Aero::default(),
        }
    }
}

impl Options {
    /// The SI as printed: printed added-mass pitch term, planar rate, spanwise flow kept.
    pub fn as_printed() -> Self {
        Options {
            added_mass: AddedMassPitch::AsPrinted,
            pitch_rate: PitchRate::Planar,
            spanwise: Spanwise::Kept,
            aero: Aero::default(),
        }
    }
}

/// A validated moth: its strips and body.
#[derive(Debug, Clone)]
pub struct Moth {
    pub strips: StripTable,
    pub body: BodyParams,
}

impl Moth {
    pub fn new(strips: StripTable, body: BodyParams) -> Result<Self, ModelError> {
        crate::limits::check_n_strips(strips.n_strips)?;
        check_scalar("mass", body.mass, true)?;
        check_scalar("length", body.length, true)?;
        check_scalar("hinge x_l", body.hinge_x, false)?;
        check_scalar("hinge z_l", body.hinge_z, false)?;
        if !body.wing_mass.is_finite() || body.wing_mass < 0.0 {
            bail!("wing_mass must be finite and >= 0, got {}", body.wing_mass);
        }
        if !(body.mass - 2.0 * body.wing_mass > 0.0) {
            bail!(
                "body mass m_t - 2 m_w must be > 0 (mass={}, wing_mass={})",
                body.mass,
                body.wing_mass
            );
        }
        Ok(Moth { strips, body })
    }
}

impl Constants {
    /// The field names (as Python spells them) and values, in declaration order.
    pub fn fields(&self) -> [(&'static str, f64); 5] {
        [
            ("rho", self.rho),
            ("mu", self.mu),
            ("g", self.g),
            ("rho_body", self.rho_body),
            ("k_induced", self.k_induced),
        ]
    }

    pub fn check(&self) -> Result<(), ModelError> {
        for (name, x) in self.fields() {
            check_scalar(name, x, true)?;
        }
        Ok(())
    }
}

/// One time step, both wings, body frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct SampleOut {
    pub f_tra: V3,
    pub f_rot: V3,
    pub f_adm: V3,
    pub m_tra: V3,
    pub m_rot: V3,
    pub m_adm: V3,
    pub f_inr: V3,
    pub p_inr: f64,
    /// `1/2 rho sum |V_r|^3 c dr`, both wings: profile power per unit C_D,pro.
    pub p_pro_unit: f64,
    /// z_b component of the profile-drag force per unit C_D,pro, both wings.
    pub f_pro_z_unit: f64,
    pub p_par: f64,
    /// Body drag force (N, body frame, at the COM).
    pub f_body: V3,
    pub chi_e: f64,
    /// |V| at r = r2 (m/s) and the cosine of the angle of attack there.
    pub v_r2: f64,
    pub cos_alpha_e_r2: f64,
}

/// Wingstroke means and powers.
#[derive(Debug, Clone, Copy, Default)]
pub struct Summary {
    pub n_samples: usize,
    pub f_tra: V3,
    pub f_rot: V3,
    pub f_adm: V3,
    pub m_tra: V3,
    pub m_rot: V3,
    pub m_adm: V3,
    pub f_inr: V3,
    pub p_inr: f64,
    pub p_inr_abs: f64,
    pub p_par: f64,
    pub f_body: V3,
    /// Undefined (NaN) where the induced speed is: see `induced_defined`.
    pub p_pro: f64,
    pub p_ind: f64,
    pub p_tot: f64,
    pub induced_defined: bool,
    pub v_ind0: f64,
    pub v_ind: f64,
    pub reynolds: f64,
    pub cd_pro: f64,
    pub f_up_pro: f64,
    pub v_mean_r2: f64,
    pub phi_pp: f64,
    pub beta_mean: f64,
    pub body_speed: f64,
}

impl Summary {
    pub fn force(&self) -> V3 {
        self.f_tra + self.f_rot + self.f_adm
    }
    pub fn moment(&self) -> V3 {
        self.m_tra + self.m_rot + self.m_adm
    }
}

/// Per-evaluation constants shared by every time step.
struct Ctx<'a> {
    moth: &'a Moth,
    c: Constants,
    o: Options,
    k_l: f64,
    k_d: f64,
    v_ind0: Option<f64>,
    v_ind: Option<f64>,
    /// The mean of the samples of beta and the body's speed from the means of u and w (taken
    /// once for the evaluation).
    beta_mean: f64,
    body_speed: f64,
    width: f64,
    with_power: bool,
    /// `(sin beta_r, cos beta_r)`.
    sc_br: (f64, f64),
    /// The polars are the SI's: the vectorised polynomial strip loops apply.
    fast: bool,
    /// Wagner factor on the translational lift per sample (empty: no delay).
    wagner: Vec<f64>,
}

impl<'a> Ctx<'a> {
    fn new(
        moth: &'a Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options,
        with_power: bool,
    ) -> Result<Self, ModelError> {
        check_scalar("k_L", k_l, false)?;
        check_scalar("k_D", k_d, false)?;
        c.check()?;
        o.aero.check()?;
        let bd = &moth.body;
        let (um, wm) = (st.mean(U), st.mean(W));
        let body_speed = (um * um + wm * wm).sqrt();
        let beta_mean = st.mean(BETA);
        let v_ind0 = power::induced_speed_hover(
            bd.mass * c.g,
            c.rho,
            st.phi_pp(),
            moth.strips.length,
            beta_mean,
        );
        Ok(Ctx {
            beta_mean,
            body_speed,
            moth,
            c: *c,
            o: *o,
            k_l,
            k_d,
            v_ind0,
            v_ind: v_ind0.map(|v0| power::induced_speed(v0, c.k_induced, body_speed)),
            width: power::body_width(bd.mass - 2.0 * bd.wing_mass, bd.length, c.rho_body),
            with_power,
            sc_br: st.beta_r.sin_cos(),
            fast: o.aero.polars_are_manduca(),
            wagner: Vec::new(),
        })
    }

    /// [`Ctx::new`] with the Wagner factors of `st` when the delay is on.
    fn with_wagner(
        moth: &'a Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options,
        with_power: bool,
    ) -> Result<Self, ModelError> {
        let mut cx = Ctx::new(moth, st, k_l, k_d, c, o, with_power)?;
        if let Some(scale) = o.aero.wagner {
            cx.wagner = wagner_factors(&cx, st, scale);
        }
        Ok(cx)
    }

    /// The profile sums are taken: power asked for, and the induced speed defined.
    #[inline(always)]
    fn profile(&self) -> bool {
        self.with_power && self.v_ind.is_some()
    }

    /// `k_L` times the Wagner factor of sample `i`.
    #[inline]
    fn k_l_at(&self, i: usize) -> f64 {
        if self.wagner.is_empty() {
            self.k_l
        } else {
            self.k_l * self.wagner[i]
        }
    }
}

mod outputs;
mod sample;
mod wagner;
pub use outputs::*;
pub use sample::*;
pub use wagner::*;

/// Evaluate over the sampled wingstroke `st`, calling `sink(i, &out)` for each sample.
///
/// `with_power = false` skips the profile-power strip loop (the trim needs only forces).
pub fn run(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options, with_power: bool,
    sink: impl FnMut(usize, &SampleOut),
) -> Result<Summary, ModelError> {
    run_in(moth, st, k_l, k_d, c, o, with_power, &mut Workspace::new(moth), sink)
}

/// [`run`] with the buffers of `ws` (a batch keeps one per thread).
pub fn run_in(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options, with_power: bool,
    ws: &mut Workspace, mut sink: impl FnMut(usize, &SampleOut),
) -> Result<Summary, ModelError> {
    let sums = |cx: &Ctx, ws: &mut Workspace| sample_sums(cx, st, ws, &mut sink);
    summarise(moth, st, k_l, k_d, c, o, with_power, ws, sums)
}

/// The means of [`run_in`] (no per-sample outputs); with `parallel`, the samples' two parts
/// side by side on rayon's pool (the same bits: [`split_point`]), for one evaluation alone
/// (a trim's residual).
pub fn run_means_in(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options, with_power: bool,
    ws: &mut Workspace, parallel: bool,
) -> Result<Summary, ModelError> {
    if !parallel {
        return run_in(moth, st, k_l, k_d, c, o, with_power, ws, |_, _| {});
    }
    let sums = |cx: &Ctx, ws: &mut Workspace| sample_sums_parallel(cx, st, ws);
    summarise(moth, st, k_l, k_d, c, o, with_power, ws, sums)
}

/// One evaluation's [`Summary`] from the sums of its samples (`sums`, given the context and
/// the prepared buffers).
fn summarise(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options, with_power: bool,
    ws: &mut Workspace, sums: impl FnOnce(&Ctx, &mut Workspace) -> Acc,
) -> Result<Summary, ModelError> {
    let cx = Ctx::with_wagner(moth, st, k_l, k_d, c, o, with_power)?;
    ws.prepare(moth, st);
    let bd = &moth.body;
    let weight = bd.mass * c.g;
    let phi_pp = st.phi_pp();
    let (beta_mean, body_speed) = (cx.beta_mean, cx.body_speed);
    let (v_ind0, v_ind) = (cx.v_ind0, cx.v_ind);
    let acc = sums(&cx, ws);
    let (mut m, pro, fz, vbar) = (acc.m, acc.pro, acc.fz, acc.vbar);
    m.n_samples = st.n;
    let inv = 1.0 / st.n as f64;
    for v in [
        &mut m.f_tra,
        &mut m.f_rot,
        &mut m.f_adm,
        &mut m.m_tra,
        &mut m.m_rot,
        &mut m.m_adm,
        &mut m.f_inr,
        &mut m.f_body,
    ] {
        *v *= inv;
    }
    m.p_inr *= inv;
    m.p_inr_abs *= inv;
    m.p_par *= inv;
    m.v_mean_r2 = vbar * inv;
    m.phi_pp = phi_pp;
    m.beta_mean = beta_mean;
    m.body_speed = body_speed;
    let nan = f64::NAN;
    let re_per_speed = c.rho * moth.strips.mean_chord() / c.mu;
    m.reynolds = m.v_mean_r2 * re_per_speed;
    m.induced_defined = v_ind.is_some() && m.reynolds > 0.0;
    m.v_ind0 = v_ind0.unwrap_or(nan);
    m.v_ind = v_ind.unwrap_or(nan);
    let powers = match (v_ind, with_power) {
        (Some(vi), true) => {
            power::stroke_power(m.v_mean_r2, pro * inv, fz * inv, m.p_par, vi, weight, re_per_speed)
        }
        _ => None,
    };
    [m.cd_pro, m.p_pro, m.f_up_pro, m.p_ind, m.p_tot] = match powers {
        Some([_, cd, pp, fu, pi, pt]) => [cd, pp, fu, pi, pt],
        None => [nan; 5],
    };
    let f = m.force();
    let mo = m.moment();
    if !(f.iter().chain(mo.iter()).all(|x| x.is_finite())
        && m.p_inr_abs.is_finite()
        && m.p_par.is_finite())
    {
        bail!("the model produced a non-finite mean force or moment; check the inputs' magnitudes");
    }
    Ok(m)
}

/// Time series of one evaluation, row-major `(N, 3)` where vectors.
#[derive(Debug, Clone, Default)]
pub struct Series {
    pub n: usize,
    pub f_tra: Vec<f64>,
    pub f_rot: Vec<f64>,
    pub f_adm: Vec<f64>,
    pub m_tra: Vec<f64>,
    pub m_rot: Vec<f64>,
    pub m_adm: Vec<f64>,
    pub f_inr: Vec<f64>,
    pub f_body: Vec<f64>,
    pub p_inr: Vec<f64>,
    /// Profile power (W), both wings (NaN where undefined).
    pub p_pro: Vec<f64>,
    pub p_par: Vec<f64>,
    pub chi_e: Vec<f64>,
    pub v_r2: Vec<f64>,
    pub alpha_e_r2: Vec<f64>,
}

/// Evaluate and keep the time series.
pub fn evaluate(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options,
) -> Result<(Series, Summary), ModelError> {
    evaluate_with(moth, st, k_l, k_d, c, o, true)
}

/// [`evaluate`], skipping the profile-power loop when `with_power` is false (the powers are
/// then NaN).
pub fn evaluate_with(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options, with_power: bool,
) -> Result<(Series, Summary), ModelError> {
    let n = st.n;
    let mut s = Series {
        n,
        f_tra: vec![0.0; 3 * n],
        f_rot: vec![0.0; 3 * n],
        f_adm: vec![0.0; 3 * n],
        m_tra: vec![0.0; 3 * n],
        m_rot: vec![0.0; 3 * n],
        m_adm: vec![0.0; 3 * n],
        f_inr: vec![0.0; 3 * n],
        f_body: vec![0.0; 3 * n],
        p_inr: vec![0.0; n],
        p_pro: vec![0.0; n],
        p_par: vec![0.0; n],
        chi_e: vec![0.0; n],
        v_r2: vec![0.0; n],
        alpha_e_r2: vec![0.0; n],
    };
    let mut pro_unit = vec![0.0; n];
    let m = run(moth, st, k_l, k_d, c, o, with_power, |i, out| {
        let put = |dst: &mut Vec<f64>, v: &V3| dst[3 * i..3 * i + 3].copy_from_slice(v.as_slice());
        put(&mut s.f_tra, &out.f_tra);
        put(&mut s.f_rot, &out.f_rot);
        put(&mut s.f_adm, &out.f_adm);
        put(&mut s.m_tra, &out.m_tra);
        put(&mut s.m_rot, &out.m_rot);
        put(&mut s.m_adm, &out.m_adm);
        put(&mut s.f_inr, &out.f_inr);
        put(&mut s.f_body, &out.f_body);
        s.p_inr[i] = out.p_inr;
        pro_unit[i] = out.p_pro_unit;
        s.p_par[i] = out.p_par;
        s.chi_e[i] = out.chi_e;
        s.v_r2[i] = out.v_r2;
        s.alpha_e_r2[i] = out.cos_alpha_e_r2.acos();
    })?;
    for (p, u) in s.p_pro.iter_mut().zip(&pro_unit) {
        *p = m.cd_pro * u;
    }
    for (name, v) in [
        ("force", &s.f_tra),
        ("force", &s.f_rot),
        ("force", &s.f_adm),
        ("moment", &s.m_tra),
        ("moment", &s.m_rot),
        ("moment", &s.m_adm),
        ("inertial force", &s.f_inr),
        ("inertial power", &s.p_inr),
    ] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            bail!(
                "the model produced a non-finite {name} at sample {}",
                i / if v.len() == n { 1 } else { 3 }
            );
        }
    }
    Ok((s, m))
}

#[cfg(test)]
mod tests;
