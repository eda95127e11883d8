//! The per-strip and per-term outputs: the strip forces and the forces per basis function,
//! from the wing's state of [`crate::wing::geom`] ([`wing_state`]).
use super::*;

/// The wing's frame, motion and airflow at one sample ([`crate::wing::geom`], as the sample
/// loop has them) for the per-strip and per-term outputs and the Wagner factors; `k` the
/// evaluation's constants ([`Kc::new`], built once per evaluation).
#[inline]
pub(super) fn wing_state(k: &crate::wing::GeomK<f64>, s: &State) -> crate::wing::Geom<f64> {
    crate::wing::geom(k, s, &crate::wing::trig(s), false)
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
pub fn strip_series(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options,
) -> Result<StripSeries, ModelError> {
    crate::limits::check_strip_samples(st.n, moth.strips.n_strips)?;
    let cx = Ctx::with_wagner(moth, st, k_l, k_d, c, o, false)?;
    let gk = Kc::new(&cx).geom;
    let tab = &moth.strips;
    let ae = &o.aero;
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
        let ws = wing_state(&gk, &s);
        let (r, plate) = (ws.r(), ws.plate());
        let pterm = (s.ddphi * ws.sa + s.dphi * ws.ah1 * ws.ca) * ae.am_translational;
        let k_li = cx.k_l_at(i);
        let kdamp = -0.5 * rho * ae.rotational_drag * ws.ah1.abs() * ws.ah1;
        for j in 0..ns {
            let rr = tab.r[j];
            let v = ws.a + ws.b_full * rr;
            let (vmag, cn, cvl, cvd) = if cx.fast {
                aero::translational(v.x, v.y, v.z, &plate, k_li, k_d)
            } else {
                aero::translational_polar(v.x, v.y, v.z, &plate, &ae.lift, &ae.drag, k_li, k_d)
            };
            let q = 0.5 * rho * tab.c_dr[j];
            let lift = q * (ws.n_w * cn + v * cvl);
            let drag = q * cvd * v;
            let mut rot = ws.n_w * (rho * ws.ah1 * ae.rotational * vmag * tab.crot_dr[j]);
            if ae.rotational_drag != 0.0 {
                rot += ws.n_w * (kdamp * tab.rd_dr[j]);
            }
            let qterm = ae.am_pitch
                * match o.added_mass {
                    AddedMassPitch::PotentialFlow => ws.ah2 * tab.h[j] * tab.c2_dr[j],
                    AddedMassPitch::AsPrinted => ws.ah2 * tab.c3_dr[j],
                };
            let adm =
                ws.n_w * (crate::wing::added_mass_scale(rho) * (pterm * rr * tab.c2_dr[j] + qterm));
            let k = (i * ns + j) * 3;
            for (dst, f) in [
                (&mut out.lift, lift),
                (&mut out.drag, drag),
                (&mut out.rotational, rot),
                (&mut out.added_mass, adm),
            ] {
                dst[k..k + 3].copy_from_slice((r * f).as_slice());
            }
            let cos_ae = if vmag > 0.0 { (-ws.b_w.dot(&v) / vmag).clamp(-1.0, 1.0) } else { 1.0 };
            out.alpha_e[i * ns + j] = cos_ae.acos();
        }
    }
    for (name, v) in [
        ("lift", &out.lift),
        ("drag", &out.drag),
        ("rotational", &out.rotational),
        ("added_mass", &out.added_mass),
    ] {
        if v.iter().any(|x| !x.is_finite()) {
            bail!(
                "the model produced a non-finite {name} strip force; check the inputs' magnitudes"
            );
        }
    }
    Ok(out)
}

/// The flat names of the linear coefficients of [`Aero`], in the order of [`TermSeries`]:
/// the lift and drag basis functions, `C_R`, the two added-mass parts, the rotational damping.
pub const TERM_NAMES: [&str; N_TERMS] = [
    "C_L.sin_cos",
    "C_L.sin2_cos",
    "C_L.sin3",
    "C_L.one",
    "C_L.sin_w",
    "C_L.cos_w",
    "C_D.sin_cos",
    "C_D.sin2_cos",
    "C_D.sin3",
    "C_D.one",
    "C_D.sin_w",
    "C_D.cos_w",
    "C_R",
    "added_mass.translational",
    "added_mass.pitch",
    "rotational_drag",
];
pub const N_TERMS: usize = 2 * aero::N_BASIS + 4;

impl Aero {
    /// The values of [`TERM_NAMES`]: `force = sum_k value_k term_force_k`.
    pub fn term_values(&self) -> [f64; N_TERMS] {
        let mut v = [0.0; N_TERMS];
        v[..6].copy_from_slice(&self.lift.coef);
        v[6..12].copy_from_slice(&self.drag.coef);
        v[12] = self.rotational;
        v[13] = self.am_translational;
        v[14] = self.am_pitch;
        v[15] = self.rotational_drag;
        v
    }
}

/// Term forces and moments over the wingstroke: `(N_TERMS, N, 3)` row-major, both wings, body
/// frame, about the COM. Term k is the aerodynamic force with coefficient k at 1 and every
/// other at 0 (the trim factors, the polars' frequencies and the Wagner factor applied), so
/// the evaluation's force is `sum_k value_k force[k]`.
#[derive(Debug, Clone, Default)]
pub struct TermSeries {
    pub n: usize,
    pub force: Vec<f64>,
    pub moment: Vec<f64>,
    /// With the Wagner delay on, `d ln W_i / d scale` of each sample's Wagner factor (which
    /// multiplies every lift term of that sample); zeros when it is off.
    pub wagner_dscale: Vec<f64>,
}

/// The term decomposition of docs/model.md section 4.8, from one pass of per-term strip sums.
pub fn term_series(
    moth: &Moth, st: &States, k_l: f64, k_d: f64, c: &Constants, o: &Options,
) -> Result<TermSeries, ModelError> {
    crate::limits::check_term_samples(st.n)?;
    let cx = Ctx::with_wagner(moth, st, k_l, k_d, c, o, false)?;
    let gk = Kc::new(&cx).geom;
    let tab = &moth.strips;
    let ae = &o.aero;
    let n = st.n;
    let wagner_dscale = match o.aero.wagner {
        Some(scale) => wagner_scale_slopes(&cx, st, scale),
        None => vec![0.0; n],
    };
    let mut out = TermSeries {
        n,
        force: vec![0.0; N_TERMS * n * 3],
        moment: vec![0.0; N_TERMS * n * 3],
        wagner_dscale,
    };
    let rho = c.rho;
    let h = 0.5 * rho;
    let y = V3::new(0.0, 1.0, 0.0);
    for i in 0..n {
        let s = st.at(i);
        let ws = wing_state(&gk, &s);
        let (a, b, n_w, r) = (ws.a, ws.b_full, ws.n_w, ws.r());
        let t = aero::term_sums(tab, a.into(), b.into(), &ws.plate(), ae.lift.w, ae.drag.w);
        let kl = h * cx.k_l_at(i);
        let kd = h * k_d;
        let mut put = |k: usize, f: V3, rf: V3, df: V3| {
            let m = ws.l1_w.cross(&f) + y.cross(&rf) + ws.b_w.cross(&df);
            let o = (k * n + i) * 3;
            out.force[o..o + 3].copy_from_slice(both_wings_force(&(r * f)).as_slice());
            out.moment[o..o + 3].copy_from_slice(both_wings_moment(&(r * m)).as_slice());
        };
        for k in 0..aero::N_BASIS {
            let l = &t.lift[k];
            put(
                k,
                kl * (n_w * l[0] + a * l[3] + b * l[4]),
                kl * (n_w * l[1] + a * l[4] + b * l[5]),
                kl * (n_w * l[2] + a * l[6] + b * l[7]),
            );
            let d = &t.drag[k];
            put(
                aero::N_BASIS + k,
                kd * (a * d[0] + b * d[1]),
                kd * (a * d[1] + b * d[2]),
                kd * (a * d[3] + b * d[4]),
            );
        }
        let kr = rho * ws.ah1;
        put(12, n_w * (kr * t.rot[0]), n_w * (kr * t.rot[1]), n_w * (kr * t.rot[2]));
        let ka = crate::wing::added_mass_scale(rho);
        let pterm = s.ddphi * ws.sa + s.dphi * ws.ah1 * ws.ca;
        for (k, (p, q)) in [(13, (pterm, 0.0)), (14, (0.0, ws.ah2))] {
            let (k0, k1, kh) = aero::added_mass_sums(tab, p, q, o.added_mass);
            put(k, n_w * (ka * k0), n_w * (ka * k1), n_w * (ka * kh));
        }
        let kdamp = -0.5 * rho * ws.ah1.abs() * ws.ah1;
        put(
            15,
            n_w * (kdamp * tab.rdamp[0]),
            n_w * (kdamp * tab.rdamp[1]),
            n_w * (kdamp * tab.rdamp[2]),
        );
    }
    if out.force.iter().chain(out.moment.iter()).any(|x| !x.is_finite()) {
        bail!("the model produced a non-finite term force; check the inputs' magnitudes");
    }
    Ok(out)
}
