//! Strip aerodynamics (MODEL.md section 4): translational (lift and drag), rotational and
//! added-mass forces, summed over strips in the wing frame.
//!
//! The relative airflow at strip radius r is linear in r, `V = A + B r`. Every strip force is a
//! combination of the plate normal `n` and `V` itself, so a time step needs only scalar sums
//! over the strips; vectors and moments are assembled after the sums.

use crate::strips::{StripTable, LANES};

/// Lift coefficient polynomial of the SI's [7] (Manduca sexta wing, its reference 10).
pub const CL1: f64 = 1.552;
pub const CL2: f64 = 1.725;
/// Drag coefficient polynomial of the SI's [8].
pub const CD1: f64 = 0.0596;
pub const CD3: f64 = 3.598;

/// Below this, `1 - (Vhat . n)^2` is treated as zero: the lift direction q vanishes.
const TINY: f64 = 1e-300;

/// The plate at feathering angle alpha, in the wing frame: chord unit vector (trailing to
/// leading edge) `b = (cos a, 0, -sin a)` and dorsal normal `n = (-sin a, 0, -cos a)`.
#[derive(Debug, Clone, Copy)]
pub struct Plate {
    pub bx: f64,
    pub bz: f64,
    pub nx: f64,
    pub nz: f64,
}

impl Plate {
    pub fn new(alpha: f64) -> Self {
        let (s, c) = alpha.sin_cos();
        Plate { bx: c, bz: -s, nx: -s, nz: -c }
    }
}

/// Translational force of one strip per `1/2 rho c dr`, as `cn n + (cv_lift + cv_drag) V`.
///
/// Returns `(|V|, cn, cv_lift, cv_drag)`. With `Vhat . n = nv`, `cos(alpha_r) = |b . Vhat|`,
/// `sin(alpha_r) = sqrt(1 - (b . Vhat)^2)`, the lift direction
/// `Lhat = sign(nv) (n - nv Vhat) / sqrt(1 - nv^2)` is `q / |q|` of the SI's [11]; where `q` or
/// `V` vanishes the force is zero.
#[inline(always)]
pub fn translational(vx: f64, vy: f64, vz: f64, p: &Plate, k_l: f64, k_d: f64) -> (f64, f64, f64, f64) {
    let vv = vx * vx + vy * vy + vz * vz;
    let inv = if vv > 0.0 { 1.0 / vv.sqrt() } else { 0.0 };
    let vmag = vv * inv;
    let bv = (vx * p.bx + vz * p.bz) * inv;
    let nv = (vx * p.nx + vz * p.nz) * inv;
    let ca = bv.abs();
    let sa = (1.0 - bv * bv).max(0.0).sqrt();
    let cl = k_l * ca * sa * (CL1 + CL2 * sa);
    let cd = k_d * sa * (CD1 * ca + CD3 * sa * sa);
    let s2 = 1.0 - nv * nv;
    let linv = if s2 > TINY { 1.0 / s2.sqrt() } else { 0.0 };
    let sg = if nv > 0.0 { 1.0 } else if nv < 0.0 { -1.0 } else { 0.0 };
    let g = cl * vmag * linv;
    (vmag, g * vmag * sg, -g * nv.abs(), cd * vmag)
}

/// Strip sums of the translational and rotational forces at one time step.
///
/// Translational: `F = 1/2 rho [ n TN0 + A TV0 + B TV1 ]`, `sum r dF = 1/2 rho [n TN1 + A TV1 + B TV2]`,
/// `sum d dF = 1/2 rho [n TND + A TVD + B TVRD]`. Rotational: `F = rho ah' ROT0 n`, and
/// `sum r dF`, `sum h dF` with ROT1, ROTH.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sums {
    pub tn0: f64,
    pub tn1: f64,
    pub tnd: f64,
    pub tv0: f64,
    pub tv1: f64,
    pub tv2: f64,
    pub tvd: f64,
    pub tvrd: f64,
    pub rot0: f64,
    pub rot1: f64,
    pub roth: f64,
}

/// The vector instruction set the strip loops use on this CPU: 1 = AVX2 + FMA, 0 = the
/// portable (SSE2) build. `MOTHBEM_SIMD=0` forces the portable loops (for benchmarks and for
/// checking that both agree). An AVX-512 build of the same loops measured slower here (see
/// the README's performance section), so it is not offered.
#[cfg(target_arch = "x86_64")]
pub fn simd_level() -> u8 {
    use std::sync::OnceLock;
    static LEVEL: OnceLock<u8> = OnceLock::new();
    *LEVEL.get_or_init(|| {
        let hw = u8::from(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma"));
        let cap = std::env::var("MOTHBEM_SIMD").ok().and_then(|v| v.parse::<u8>().ok()).unwrap_or(1);
        hw.min(cap)
    })
}

/// Portable builds use no runtime-selected vector paths.
#[cfg(not(target_arch = "x86_64"))]
pub fn simd_level() -> u8 {
    0
}

/// Scratch arrays for [`strip_sums`], sized once per evaluation (no allocation per sample).
#[derive(Debug, Clone)]
pub struct Scratch {
    an: Vec<f64>,
    av: Vec<f64>,
    ar: Vec<f64>,
}

impl Scratch {
    pub fn new(tab: &StripTable) -> Self {
        Scratch { an: vec![0.0; tab.n_padded], av: vec![0.0; tab.n_padded], ar: vec![0.0; tab.n_padded] }
    }
}

/// Per-strip force factors for `V = A + B r`: a plain element-wise loop that the compiler
/// vectorises (no reductions, no branches).
#[inline(always)]
fn strip_factors(tab: &StripTable, a: [f64; 3], b: [f64; 3], p: &Plate, k_l: f64, k_d: f64, sc: &mut Scratch) {
    let n = tab.n_padded;
    let (r, cdr, crot) = (&tab.r[..n], &tab.c_dr[..n], &tab.crot_dr[..n]);
    let (an, av, ar) = (&mut sc.an[..n], &mut sc.av[..n], &mut sc.ar[..n]);
    for i in 0..n {
        let rr = r[i];
        let (vmag, cn, cvl, cvd) = translational(a[0] + b[0] * rr, a[1] + b[1] * rr, a[2] + b[2] * rr, p, k_l, k_d);
        an[i] = cn * cdr[i];
        av[i] = (cvl + cvd) * cdr[i];
        ar[i] = vmag * crot[i];
    }
}

/// `K` dot products of `x` with the columns `cols`, with independent lane accumulators so the
/// reduction vectorises.
#[inline(always)]
fn dots<const K: usize>(x: &[f64], cols: [&[f64]; K]) -> [f64; K] {
    const W: usize = 2 * LANES;
    let n = x.len() / W * W;
    let mut acc = [[0.0f64; W]; K];
    for j in (0..n).step_by(W) {
        let xs = &x[j..j + W];
        for k in 0..K {
            let cs = &cols[k][j..j + W];
            for l in 0..W {
                acc[k][l] += xs[l] * cs[l];
            }
        }
    }
    let mut out = [0.0; K];
    for k in 0..K {
        out[k] = acc[k].iter().sum::<f64>() + (n..x.len()).map(|i| x[i] * cols[k][i]).sum::<f64>();
    }
    out
}

#[inline(always)]
fn strip_sums_impl(tab: &StripTable, a: [f64; 3], b: [f64; 3], p: &Plate, k_l: f64, k_d: f64, sc: &mut Scratch) -> Sums {
    strip_factors(tab, a, b, p, k_l, k_d, sc);
    let g = &tab.geo;
    let [tn0, tn1, tnd] = dots(&sc.an, [&g.one, &tab.r, &tab.d]);
    let [tv0, tv1, tv2, tvd, tvrd] = dots(&sc.av, [&g.one, &tab.r, &g.r2, &tab.d, &g.rd]);
    let [rot0, rot1, roth] = dots(&sc.ar, [&g.one, &tab.r, &tab.h]);
    Sums { tn0, tn1, tnd, tv0, tv1, tv2, tvd, tvrd, rot0, rot1, roth }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn strip_sums_avx2(tab: &StripTable, a: [f64; 3], b: [f64; 3], p: &Plate, k_l: f64, k_d: f64, sc: &mut Scratch) -> Sums {
    strip_sums_impl(tab, a, b, p, k_l, k_d, sc)
}

/// The inner loop: sums over strips for `V = A + B r` (wing frame). Uses AVX2 where the CPU
/// has it (checked at run time), the portable build otherwise; both give the same sums to
/// rounding.
pub fn strip_sums(tab: &StripTable, a: [f64; 3], b: [f64; 3], p: &Plate, k_l: f64, k_d: f64, sc: &mut Scratch) -> Sums {
    #[cfg(target_arch = "x86_64")]
    {
        if simd_level() >= 1 {
            // SAFETY: the CPU supports the features the function was compiled for.
            return unsafe { strip_sums_avx2(tab, a, b, p, k_l, k_d, sc) };
        }
    }
    strip_sums_impl(tab, a, b, p, k_l, k_d, sc)
}

#[inline(always)]
fn profile_sums_impl(tab: &StripTable, a: [f64; 3], b: [f64; 3], sc: &mut Scratch) -> (f64, f64, f64) {
    let n = tab.n_padded;
    let (r, cdr) = (&tab.r[..n], &tab.c_dr[..n]);
    let (p3, q) = (&mut sc.an[..n], &mut sc.av[..n]);
    for i in 0..n {
        let rr = r[i];
        let (x, y, z) = (a[0] + b[0] * rr, a[1] + b[1] * rr, a[2] + b[2] * rr);
        let vv = x * x + y * y + z * z;
        let vm = vv.sqrt();
        p3[i] = vv * vm * cdr[i];
        q[i] = vm * cdr[i];
    }
    let [s3] = dots(&sc.an, [&tab.geo.one]);
    let [q0, q1] = dots(&sc.av, [&tab.geo.one, &tab.r]);
    (s3, q0, q1)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn profile_sums_avx2(tab: &StripTable, a: [f64; 3], b: [f64; 3], sc: &mut Scratch) -> (f64, f64, f64) {
    profile_sums_impl(tab, a, b, sc)
}

/// Profile sums for `V_r = A + B r`: `(sum |V_r|^3 c dr, sum |V_r| c dr, sum |V_r| c dr r)`.
pub fn profile_sums(tab: &StripTable, a: [f64; 3], b: [f64; 3], sc: &mut Scratch) -> (f64, f64, f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if simd_level() >= 1 {
            // SAFETY: the CPU supports the features the function was compiled for.
            return unsafe { profile_sums_avx2(tab, a, b, sc) };
        }
    }
    profile_sums_impl(tab, a, b, sc)
}

/// Which added-mass pitch term (MODEL.md section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AddedMassPitch {
    /// `h alpha_h'' c^2`: potential-flow added mass of a plate pitching about its axis.
    PotentialFlow,
    /// `+ alpha_h'' c^3 / 4`, as the SI prints it.
    AsPrinted,
}

/// Added-mass force coefficient sums: the strip force is `k_i (-n)` with
/// `k_i = (pi rho/4) [ P r c^2 + Q (h c^2 | c^3/4) ] dr`, `P = phi'' sin a + phi' ah' cos a`,
/// `Q = ah''`. Returns `(sum k, sum r k, sum h k)` without the `pi rho / 4`.
pub fn added_mass_sums(tab: &StripTable, pterm: f64, qterm: f64, form: AddedMassPitch) -> (f64, f64, f64) {
    let m = &tab.am;
    match form {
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// The SI's coefficients written with explicit angles.
    fn cl(a: f64) -> f64 {
        CL1 * a.sin() * a.cos() + CL2 * a.sin().powi(2) * a.cos()
    }
    fn cd(a: f64) -> f64 {
        CD1 * a.sin() * a.cos() + CD3 * a.sin().powi(3)
    }

    proptest! {
        #[test]
        fn translational_matches_the_literal_formulas(alpha in 0.0f64..3.14, vx in -3.0f64..3.0,
                                                     vy in -3.0f64..3.0, vz in -3.0f64..3.0,
                                                     kl in 0.5f64..2.0, kd in 0.5f64..2.0) {
            let p = Plate::new(alpha);
            let (vmag, cn, cvl, cvd) = translational(vx, vy, vz, &p, kl, kd);
            let v = nalgebra::Vector3::new(vx, vy, vz);
            let vh = v / v.norm();
            let b = nalgebra::Vector3::new(alpha.cos(), 0.0, -alpha.sin());
            let n = nalgebra::Vector3::new(-alpha.sin(), 0.0, -alpha.cos());
            let ae = (-b.dot(&vh)).clamp(-1.0, 1.0).acos();
            let ar = if ae <= std::f64::consts::FRAC_PI_2 { ae } else { std::f64::consts::PI - ae };
            let q = vh.dot(&n) * (vh.cross(&n)).cross(&vh);
            let lhat = if q.norm() > 1e-12 { q / q.norm() } else { nalgebra::Vector3::zeros() };
            let expect = v.norm_squared() * (kl * cl(ar) * lhat + kd * cd(ar) * vh);
            let got = cn * n + (cvl + cvd) * v;
            assert_relative_eq!(vmag, v.norm(), epsilon = 1e-12);
            prop_assert!((got - expect).norm() <= 1e-9 * (1.0 + expect.norm()));
        }
    }

    #[test]
    fn no_flow_gives_no_force() {
        let (vmag, cn, cvl, cvd) = translational(0.0, 0.0, 0.0, &Plate::new(0.3), 1.0, 1.0);
        assert_eq!((vmag, cn, cvl, cvd), (0.0, 0.0, 0.0, 0.0));
        // pure spanwise flow: alpha_e = 90 deg, all drag
        let (_, cn, cvl, cvd) = translational(0.0, 2.0, 0.0, &Plate::new(0.3), 1.0, 1.0);
        assert_eq!((cn, cvl), (0.0, 0.0));
        assert_relative_eq!(cvd, CD3 * 2.0, epsilon = 1e-12);
    }
}
