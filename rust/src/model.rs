//! One evaluation of the blade-element model over a wingstroke (docs/model.md sections 4-8).
//!
//! Only the right wing is computed; both-wing totals follow from the mirror rule
//! ([`crate::frames::both_wings_force`]). Everything returned is for both wings, in the
//! body-attached frame (x forward, z down), SI units.

use crate::aero::{self, AddedMassPitch, Plate};
use crate::bail;
use crate::error::{check_scalar, ModelError};
use crate::frames::{both_wings_force, both_wings_moment, rx, rx_sc, ry_sc, rz_sc, M3, V3};
use crate::inertia;
use crate::kinematics::{State, States, BETA, U, W};
use crate::power;
use crate::strips::StripTable;
use std::f64::consts::PI;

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

/// The three model switches of docs/model.md section 4.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub added_mass: AddedMassPitch,
    pub pitch_rate: PitchRate,
    pub spanwise: Spanwise,
}

impl Default for Options {
    fn default() -> Self {
        Options { added_mass: AddedMassPitch::PotentialFlow, pitch_rate: PitchRate::Planar, spanwise: Spanwise::Kept }
    }
}

impl Options {
    /// The SI as printed: printed added-mass pitch term, planar rate, spanwise flow kept.
    pub fn as_printed() -> Self {
        Options { added_mass: AddedMassPitch::AsPrinted, pitch_rate: PitchRate::Planar, spanwise: Spanwise::Kept }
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
            bail!("body mass m_t - 2 m_w must be > 0 (mass={}, wing_mass={})", body.mass, body.wing_mass);
        }
        Ok(Moth { strips, body })
    }
}

impl Constants {
    /// The field names (as Python spells them) and values, in declaration order.
    pub fn fields(&self) -> [(&'static str, f64); 5] {
        [("rho", self.rho), ("mu", self.mu), ("g", self.g), ("rho_body", self.rho_body), ("k_induced", self.k_induced)]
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
    width: f64,
    with_power: bool,
    rx_br: M3,
    rx_br_y: V3,
}

impl<'a> Ctx<'a> {
    fn new(moth: &'a Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options, with_power: bool) -> Result<Self, ModelError> {
        check_scalar("k_L", k_l, false)?;
        check_scalar("k_D", k_d, false)?;
        c.check()?;
        let bd = &moth.body;
        let (um, wm) = (st.mean(U), st.mean(W));
        let body_speed = (um * um + wm * wm).sqrt();
        let v_ind0 = power::induced_speed_hover(bd.mass * c.g, c.rho, st.phi_pp(), moth.strips.length, st.mean(BETA));
        Ok(Ctx {
            moth,
            c: *c,
            o: *o,
            k_l,
            k_d,
            v_ind0,
            v_ind: v_ind0.map(|v0| power::induced_speed(v0, c.k_induced, body_speed)),
            width: power::body_width(bd.mass - 2.0 * bd.wing_mass, bd.length, c.rho_body),
            with_power,
            rx_br: rx(st.beta_r),
            rx_br_y: rx(st.beta_r) * V3::new(0.0, 1.0, 0.0),
        })
    }
}

/// The wing's frame, motion and airflow at one instant (wing frame unless noted).
struct WingState {
    /// `R_w^b` and its transpose.
    r: M3,
    rt: M3,
    /// Angular velocity of the wing frame relative to b, and its time derivative.
    omega: V3,
    domega: V3,
    /// Hinge from the COM.
    l1_w: V3,
    /// Airflow `V = A + B r`: full, and as the forces see it (spanwise switch).
    a_full: V3,
    b_full: V3,
    a: V3,
    b: V3,
    plate: Plate,
    n_w: V3,
    b_w: V3,
    /// Pitching rate and its derivative; `sin`, `cos` of alpha and of chi.
    ah1: f64,
    ah2: f64,
    sa: f64,
    ca: f64,
    sc_chi: (f64, f64),
}

fn wing_state(cx: &Ctx, s: &State) -> WingState {
    let bd = &cx.moth.body;
    let y = V3::new(0.0, 1.0, 0.0);
    // R_w^b = Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta) (frames::r_wb), from one sin_cos each.
    let (sb, cb) = s.beta.sin_cos();
    let (st, ct) = s.theta.sin_cos();
    let r: M3 = cx.rx_br * ry_sc((-sb, cb)) * rz_sc(s.phi.sin_cos()) * rx_sc((st, ct));
    let rt = r.transpose();

    // Angular velocity of the wing frame relative to b, in w: stroke-plane rotation
    // (-beta' about Rx(beta_r) y) plus sweep and deviation; and its time derivative.
    let om_a_w = rt * (-s.dbeta * cx.rx_br_y);
    let om_b_w = V3::new(s.dtheta, s.dphi * st, s.dphi * ct);
    let omega = om_a_w + om_b_w;
    let dom_a_w = rt * (-s.ddbeta * cx.rx_br_y) - omega.cross(&om_a_w);
    let dom_b_w = V3::new(
        s.ddtheta,
        s.ddphi * st + s.dphi * s.dtheta * ct,
        s.ddphi * ct - s.dphi * s.dtheta * st,
    );
    let domega = dom_a_w + dom_b_w;

    // Relative airflow V = A + B r in w [2].
    let sc_chi = s.chi.sin_cos();
    let l1_b = ry_sc(sc_chi) * V3::new(bd.hinge_x, 0.0, bd.hinge_z); // frames::r_lb
    let l1_w = rt * l1_b;
    let vb_w = rt * V3::new(s.u, 0.0, s.w);
    let omb_w = rt * V3::new(0.0, s.dchi, 0.0);
    let a_full = -(vb_w + omb_w.cross(&l1_w));
    let b_full = -(omega.cross(&y));
    let (a, b) = match cx.o.spanwise {
        Spanwise::Kept => (a_full, b_full),
        Spanwise::Removed => (V3::new(a_full.x, 0.0, a_full.z), V3::new(b_full.x, 0.0, b_full.z)),
    };

    let (sa, ca) = s.alpha.sin_cos();
    let plate = Plate { bx: ca, bz: -sa, nx: -sa, nz: -ca }; // Plate::new(alpha)
    let n_w = V3::new(plate.nx, 0.0, plate.nz);
    let b_w = V3::new(plate.bx, 0.0, plate.bz);

    // Pitching rate and its derivative.
    let (ah1, ah2) = match cx.o.pitch_rate {
        PitchRate::Planar => (s.dalpha - s.dbeta, s.ddalpha - s.ddbeta),
        PitchRate::Exact => (s.dalpha + omega.y, s.ddalpha + domega.y),
    };
    WingState { r, rt, omega, domega, l1_w, a_full, b_full, a, b, plate, n_w, b_w, ah1, ah2, sa, ca, sc_chi }
}

/// Compute one time step.
fn step(cx: &Ctx, s: &State, sc: &mut aero::Scratch) -> SampleOut {
    let tab = &cx.moth.strips;
    let bd = &cx.moth.body;
    let y = V3::new(0.0, 1.0, 0.0);
    let WingState { r, rt, omega, domega, l1_w, a_full, b_full, a, b, plate, n_w, b_w, ah1, ah2, sa, ca, sc_chi } =
        wing_state(cx, s);

    let rho = cx.c.rho;
    // Translational and rotational [5]-[14].
    let sm = aero::strip_sums(tab, a.into(), b.into(), &plate, cx.k_l, cx.k_d, sc);
    let h = 0.5 * rho;
    let f_tra = h * (n_w * sm.tn0 + a * sm.tv0 + b * sm.tv1);
    let r_tra = h * (n_w * sm.tn1 + a * sm.tv1 + b * sm.tv2);
    let d_tra = h * (n_w * sm.tnd + a * sm.tvd + b * sm.tvrd);
    let kr = rho * ah1;
    let f_rot = n_w * (kr * sm.rot0);
    let r_rot = n_w * (kr * sm.rot1);
    let h_rot = n_w * (kr * sm.roth);
    // Added mass [15]-[16].
    let pterm = s.ddphi * sa + s.dphi * ah1 * ca;
    let (k0, k1, kh) = aero::added_mass_sums(tab, pterm, ah2, cx.o.added_mass);
    let ka = -PI * rho / 4.0;
    let f_adm = n_w * (ka * k0);
    let r_adm = n_w * (ka * k1);
    let h_adm = n_w * (ka * kh);
    // Moments about the COM [25]-[27]: (l1 + r y + d b) x dF, summed.
    let mom = |f: V3, rf: V3, df: V3| l1_w.cross(&f) + y.cross(&rf) + b_w.cross(&df);
    let m_tra = mom(f_tra, r_tra, d_tra);
    let m_rot = mom(f_rot, r_rot, h_rot);
    let m_adm = mom(f_adm, r_adm, h_adm);

    // Inertia.
    let (fi, pi_) = inertia::inertial(&r, &omega, &domega, bd.wing_mass, tab.area, tab.s1, tab.s2);

    // |V| and angle of attack at r2 (full airflow).
    let v2 = a_full + b_full * tab.r2;
    let v_r2 = v2.norm();
    let cos_alpha_e_r2 = if v_r2 > 0.0 { (-b_w.dot(&v2) / v_r2).clamp(-1.0, 1.0) } else { 1.0 };

    // Profile power per unit C_D,pro [32]-[35].
    let (mut p_pro_unit, mut f_pro_z_unit) = (0.0, 0.0);
    if cx.with_power {
        if let Some(vi) = cx.v_ind {
            let g_w = rt * V3::new(0.0, 0.0, 1.0);
            let ar = a_full + g_w * vi;
            let (p3, q0, q1) = aero::profile_sums(tab, ar.into(), b_full.into(), sc);
            p_pro_unit = 2.0 * h * p3;
            f_pro_z_unit = 2.0 * h * (q0 * ar.dot(&g_w) + q1 * b_full.dot(&g_w));
        }
    }
    // Parasite [41]-[46].
    let chi_e = power::body_angle_of_attack(s.chi, s.u, s.w);
    let cos_chi_e = power::cos_body_angle_of_attack(sc_chi.0, sc_chi.1, s.u, s.w);
    let f_body = V3::from(power::body_drag_with_cos(rho, chi_e, cos_chi_e, bd.length, cx.width, s.u, s.w));
    let p_par = -(f_body.x * s.u + f_body.z * s.w);

    SampleOut {
        f_tra: both_wings_force(&(r * f_tra)),
        f_rot: both_wings_force(&(r * f_rot)),
        f_adm: both_wings_force(&(r * f_adm)),
        m_tra: both_wings_moment(&(r * m_tra)),
        m_rot: both_wings_moment(&(r * m_rot)),
        m_adm: both_wings_moment(&(r * m_adm)),
        f_inr: both_wings_force(&fi),
        p_inr: 2.0 * pi_,
        p_pro_unit,
        f_pro_z_unit,
        p_par,
        f_body,
        chi_e,
        v_r2,
        cos_alpha_e_r2,
    }
}

/// Evaluate over the sampled wingstroke `st`, calling `sink(i, &out)` for each sample.
///
/// `with_power = false` skips the profile-power strip loop (the trim needs only forces).
pub fn run(
    moth: &Moth,
    st: &States,
    k_l: f64,
    k_d: f64,
    c: &Constants,
    o: &Options,
    with_power: bool,
    mut sink: impl FnMut(usize, &SampleOut),
) -> Result<Summary, ModelError> {
    let cx = Ctx::new(moth, st, k_l, k_d, c, o, with_power)?;
    let bd = &moth.body;
    let weight = bd.mass * c.g;
    let phi_pp = st.phi_pp();
    let beta_mean = st.mean(BETA);
    let (um, wm) = (st.mean(U), st.mean(W));
    let body_speed = (um * um + wm * wm).sqrt();
    let (v_ind0, v_ind) = (cx.v_ind0, cx.v_ind);
    let mut m = Summary { n_samples: st.n, ..Default::default() };
    let (mut pro, mut fz, mut vbar) = (0.0, 0.0, 0.0);
    let mut sc = aero::Scratch::new(&moth.strips);
    for i in 0..st.n {
        let out = step(&cx, &st.at(i), &mut sc);
        m.f_tra += out.f_tra;
        m.f_rot += out.f_rot;
        m.f_adm += out.f_adm;
        m.m_tra += out.m_tra;
        m.m_rot += out.m_rot;
        m.m_adm += out.m_adm;
        m.f_inr += out.f_inr;
        m.p_inr += out.p_inr;
        m.p_inr_abs += out.p_inr.abs();
        m.p_par += out.p_par;
        m.f_body += out.f_body;
        pro += out.p_pro_unit;
        fz += out.f_pro_z_unit;
        vbar += out.v_r2;
        sink(i, &out);
    }
    let inv = 1.0 / st.n as f64;
    for v in [&mut m.f_tra, &mut m.f_rot, &mut m.f_adm, &mut m.m_tra, &mut m.m_rot, &mut m.m_adm, &mut m.f_inr, &mut m.f_body] {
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
    m.reynolds = c.rho * moth.strips.mean_chord() * m.v_mean_r2 / c.mu;
    m.induced_defined = v_ind.is_some() && m.reynolds > 0.0;
    if m.induced_defined && with_power {
        m.v_ind0 = v_ind0.unwrap_or(nan);
        m.v_ind = v_ind.unwrap_or(nan);
        m.cd_pro = power::cd_profile(m.reynolds);
        m.p_pro = m.cd_pro * pro * inv;
        m.f_up_pro = -m.cd_pro * fz * inv;
        m.p_ind = m.v_ind * (weight - m.f_up_pro);
        m.p_tot = m.p_ind + m.p_pro + m.p_par;
    } else {
        m.v_ind0 = v_ind0.unwrap_or(nan);
        m.v_ind = v_ind.unwrap_or(nan);
        m.cd_pro = nan;
        m.p_pro = nan;
        m.f_up_pro = nan;
        m.p_ind = nan;
        m.p_tot = nan;
    }
    let f = m.force();
    let mo = m.moment();
    if !(f.iter().chain(mo.iter()).all(|x| x.is_finite()) && m.p_inr_abs.is_finite() && m.p_par.is_finite()) {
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
pub fn evaluate(moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options) -> Result<(Series, Summary), ModelError> {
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
    let m = run(moth, st, k_l, k_d, c, o, true, |i, out| {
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
    for (name, v) in [("force", &s.f_tra), ("force", &s.f_rot), ("force", &s.f_adm), ("moment", &s.m_tra), ("moment", &s.m_rot), ("moment", &s.m_adm), ("inertial force", &s.f_inr), ("inertial power", &s.p_inr)] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            bail!("the model produced a non-finite {name} at sample {}", i / if v.len() == n { 1 } else { 3 });
        }
    }
    Ok((s, m))
}

/// Per-strip forces of the right wing over the wingstroke, body frame, `(N, n_strips, 3)`
/// row-major (the left wing's are their mirror images, [`crate::frames::mirror_force`]).
#[derive(Debug, Clone, Default)]
pub struct StripSeries {
    pub n: usize,
    pub n_strips: usize,
    pub lift: Vec<f64>,
    pub drag: Vec<f64>,
    pub rotational: Vec<f64>,
    pub added_mass: Vec<f64>,
    /// Angle of attack `alpha_e` per strip, rad, `(N, n_strips)`.
    pub alpha_e: Vec<f64>,
}

/// Per-strip lift, drag, rotational and added-mass forces (a slow, explicit loop that uses the
/// same per-strip formulas as the summed kernel: [`aero::translational`] and the factors of
/// [`aero::added_mass_sums`]).
pub fn strip_series(moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options) -> Result<StripSeries, ModelError> {
    crate::limits::check_strip_samples(st.n, moth.strips.n_strips)?;
    let cx = Ctx::new(moth, st, k_l, k_d, c, o, false)?;
    let tab = &moth.strips;
    let (n, ns) = (st.n, tab.n_strips);
    let mut out = StripSeries {
        n,
        n_strips: ns,
        lift: vec![0.0; n * ns * 3],
        drag: vec![0.0; n * ns * 3],
        rotational: vec![0.0; n * ns * 3],
        added_mass: vec![0.0; n * ns * 3],
        alpha_e: vec![0.0; n * ns],
    };
    let rho = c.rho;
    for i in 0..n {
        let s = st.at(i);
        let ws = wing_state(&cx, &s);
        let pterm = s.ddphi * ws.sa + s.dphi * ws.ah1 * ws.ca;
        for j in 0..ns {
            let rr = tab.r[j];
            let v = ws.a + ws.b * rr;
            let (vmag, cn, cvl, cvd) = aero::translational(v.x, v.y, v.z, &ws.plate, k_l, k_d);
            let q = 0.5 * rho * tab.c_dr[j];
            let lift = q * (ws.n_w * cn + v * cvl);
            let drag = q * cvd * v;
            let rot = ws.n_w * (rho * ws.ah1 * vmag * tab.crot_dr[j]);
            let qterm = match o.added_mass {
                AddedMassPitch::PotentialFlow => ws.ah2 * tab.h[j] * tab.c2_dr[j],
                AddedMassPitch::AsPrinted => ws.ah2 * tab.c3_dr[j],
            };
            let adm = ws.n_w * (-PI * rho / 4.0 * (pterm * rr * tab.c2_dr[j] + qterm));
            let k = (i * ns + j) * 3;
            for (dst, f) in [(&mut out.lift, lift), (&mut out.drag, drag), (&mut out.rotational, rot), (&mut out.added_mass, adm)] {
                dst[k..k + 3].copy_from_slice((ws.r * f).as_slice());
            }
            let cos_ae = if vmag > 0.0 { (-ws.b_w.dot(&v) / vmag).clamp(-1.0, 1.0) } else { 1.0 };
            out.alpha_e[i * ns + j] = cos_ae.acos();
        }
    }
    for (name, v) in [("lift", &out.lift), ("drag", &out.drag), ("rotational", &out.rotational), ("added_mass", &out.added_mass)] {
        if v.iter().any(|x| !x.is_finite()) {
            bail!("the model produced a non-finite {name} strip force; check the inputs' magnitudes");
        }
    }
    Ok(out)
}
