//! Every vector level against the portable one, each in a test of its own whose name names
//! the level: `cargo test` lists `simd::tests::level_avx2_...` as `ok`, and a level the host
//! lacks as `ignored` with the reason (build.rs tells the tests what the building host has;
//! this AMD EPYC host has AVX2 but no AVX-512). `--nocapture` prints what each level compared.
use super::{available, detected, run, Level};
use crate::aero::{Aero, Polar};
use crate::kinematics::{sample_fourier, Coeffs};
use crate::model::{evaluate, BodyParams, Constants, Moth, Options, PitchRate, Series};
use crate::strips::StripTable;
use crate::tangent::{jacobian, values, Body, Direction, Point, N_OUT};

/// The agreement asked of every level with the portable one (relative to each output's scale).
const REL: f64 = 1e-13;

fn moth(n: usize) -> Moth {
    let big_r = 0.048;
    let dr = big_r / n as f64;
    let r: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dr).collect();
    let c: Vec<f64> =
        r.iter().map(|&x| 0.03 * (x / big_r).powf(0.7) * (1.0 - x / big_r).powf(0.45)).collect();
    let e: Vec<f64> = c.iter().zip(&r).map(|(c, x)| c * (0.2 + 3.0 * x)).collect();
    let tab = StripTable::new(&r, &c, &e, &vec![dr; n]).unwrap();
    let body = BodyParams {
        mass: 1.57e-3,
        wing_mass: 4e-5,
        length: 0.0455,
        hinge_x: 0.005,
        hinge_z: -0.003,
    };
    Moth::new(tab, body).unwrap()
}

/// Hawkmoth-like kinematics (the crate's tests' example), with forward and vertical speed.
fn coeffs() -> Coeffs {
    let mut c = [[0.0; 7]; 7];
    c[0] = [0.60, -0.0025, 0.0027, -0.0007, -0.0194, -0.0037, -0.0025];
    c[1] = [0.4741, 0.0021, -0.0033, 0.0007, 0.0211, 0.0037, 0.0030];
    c[2] = [0.3343, 0.9570, 0.0412, 0.0174, 0.0512, -0.0815, 0.0];
    c[3] = [0.0016, 0.0050, -0.0404, -0.0215, -0.0735, -0.0109, 0.0121];
    c[4] = [1.4739, -0.0141, -0.1376, -0.0183, -0.6555, -0.0785, -0.0404];
    c[5] = [1.2, 0.0260, 0.0085, 0.0131, -0.0367, 0.0108, 0.0121];
    c[6] = [-0.1, 0.1273, -0.0181, 0.0037, 0.0092, 0.0298, 0.0039];
    c
}

/// The model switches whose paths differ: the polars of the SI (the fast strip loop), with
/// the exact pitch rate, general polars (the one-sample loops), Wagner's lift growth.
fn options() -> [Options; 4] {
    let (lift, drag) = Polar::dickinson();
    [
        Options::default(),
        Options { pitch_rate: PitchRate::Exact, ..Options::default() },
        Options { aero: Aero { lift, drag, ..Aero::default() }, ..Options::default() },
        Options { aero: Aero { wagner: Some(1.3), ..Aero::default() }, ..Options::default() },
    ]
}

/// Every output of the kernel at the active level: each time series of [`evaluate`], the
/// derivatives of the means ([`jacobian`], on this thread), the sampled kinematics, one
/// named vector each.
fn outputs() -> Vec<(String, Vec<f64>)> {
    let m = moth(37);
    let pt = Point {
        coeffs: coeffs(),
        n: 26.1,
        beta_r: 0.03,
        k_l: 1.1,
        k_d: 0.9,
        body: Body::default(),
    };
    let st = sample_fourier(&pt.coeffs, pt.n, pt.beta_r, 100);
    let mut out = vec![("kinematics".to_string(), st.data.clone())];
    for (k, o) in options().iter().enumerate() {
        let (s, _) = evaluate(&m, &st, pt.k_l, pt.k_d, &Constants::default(), o).unwrap();
        let Series {
            f_tra, f_rot, f_adm, m_tra, m_rot, m_adm, f_inr, f_body, p_inr, p_pro, ..
        } = s;
        for (name, v) in [
            ("f_tra", f_tra),
            ("f_rot", f_rot),
            ("f_adm", f_adm),
            ("m_tra", m_tra),
            ("m_rot", m_rot),
            ("m_adm", m_adm),
            ("f_inr", f_inr),
            ("f_body", f_body),
            ("p_inr", p_inr),
            ("p_pro", p_pro),
            ("chi_e", s.chi_e),
            ("v_r2", s.v_r2),
            ("alpha_e_r2", s.alpha_e_r2),
        ] {
            out.push((format!("options {k}: {name}"), v));
        }
        let mut d1 = Direction { n: 1.0, k_l: 1.0, ..Direction::default() };
        d1.coeffs[2][1] = 0.1;
        let d2 = Direction { beta_r: 1.0, k_d: -0.5, ..Direction::default() };
        let j = jacobian(&m, &pt, &[d1, d2], 64, &Constants::default(), o, true, false).unwrap();
        out.push((format!("options {k}: means"), j.value.to_vec()));
        for (i, d) in j.d.iter().enumerate() {
            out.push((format!("options {k}: derivatives {i}"), d.to_vec()));
        }
    }
    out
}

/// The largest difference of `got` from `want`, relative to each vector's largest magnitude.
fn largest_difference(got: &[(String, Vec<f64>)], want: &[(String, Vec<f64>)]) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for ((name, g), (_, w)) in got.iter().zip(want) {
        assert_eq!(g.len(), w.len(), "{name}");
        let scale = w.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in g.iter().zip(w) {
            assert_eq!(x.is_finite(), y.is_finite(), "{name}: {x} vs {y}");
            if x.is_finite() && scale > 0.0 {
                let d = (x - y).abs() / scale;
                if d > worst.0 {
                    worst = (d, name.clone());
                }
            }
        }
    }
    worst
}

/// `level` against the portable level, every output to [`REL`].
fn agrees_with_portable(level: Level) {
    assert!(level <= detected(), "{} is not on this host", level.name());
    let want = run(Level::Portable, outputs);
    let got = run(level, outputs);
    assert_eq!(got.len(), want.len());
    let (d, name) = largest_difference(&got, &want);
    eprintln!(
        "simd level {} ran: {} outputs, largest difference from portable {d:.1e} ({name})",
        level.name(),
        got.len()
    );
    assert!(d <= REL, "level {}: {name} differs from portable by {d:e}", level.name());
}

/// The portable level against the generic evaluation (tangent.rs, its own loops over the
/// strips and samples): the same means to 1e-11 (the tangent tests' tolerance; the two sum in
/// different orders).
#[test]
fn level_portable_matches_the_generic_evaluation() {
    let m = moth(37);
    let pt = Point {
        coeffs: coeffs(),
        n: 26.1,
        beta_r: 0.03,
        k_l: 1.1,
        k_d: 0.9,
        body: Body::default(),
    };
    for o in options() {
        let (a, b) = run(Level::Portable, || {
            let st = sample_fourier(&pt.coeffs, pt.n, pt.beta_r, 64);
            let s = crate::model::run(
                &m,
                &st,
                pt.k_l,
                pt.k_d,
                &Constants::default(),
                &o,
                true,
                |_, _| {},
            )
            .unwrap();
            let g = values(&m, &pt, 64, &Constants::default(), &o, true).unwrap();
            (s, g)
        });
        let (f, mo) = (a.force(), a.moment());
        let kernel = [f.x, f.y, f.z, mo.x, mo.y, mo.z];
        let scale = kernel.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for q in 0..6 {
            assert!((kernel[q] - b[q]).abs() <= 1e-11 * scale, "{q}: {} vs {}", kernel[q], b[q]);
        }
        assert_eq!(b.len(), N_OUT);
    }
    eprintln!("simd level portable ran: against the generic evaluation");
}

#[test]
#[cfg_attr(not(mothbem_host_avx2), ignore = "this host has no AVX2 + FMA")]
fn level_avx2_matches_portable() {
    agrees_with_portable(Level::Avx2);
}

#[test]
#[cfg_attr(not(mothbem_host_avx512), ignore = "this host has no AVX-512 (F, VL, DQ): not run")]
fn level_avx512_matches_portable() {
    agrees_with_portable(Level::Avx512);
}

/// What this host has and runs, printed, and the detection checked against the features one
/// by one and against what the build found.
#[test]
fn levels_on_this_host() {
    let names: Vec<&str> = available().iter().map(|l| l.name()).collect();
    let missing: Vec<&str> =
        Level::ALL.iter().filter(|l| **l > detected()).map(|l| l.name()).collect();
    eprintln!(
        "simd levels on this host: {} (tested: each against portable); not on this host: {}",
        names.join(", "),
        if missing.is_empty() { "none".to_string() } else { missing.join(", ") }
    );
    assert_eq!(available()[0], Level::Portable);
    assert_eq!(*available().last().unwrap(), detected());
    assert_eq!(detected() >= Level::Avx2, cfg!(mothbem_host_avx2));
    assert_eq!(detected() >= Level::Avx512, cfg!(mothbem_host_avx512));
    #[cfg(target_arch = "x86_64")]
    {
        use std::is_x86_feature_detected as has;
        assert_eq!(detected() >= Level::Avx2, has!("avx2") && has!("fma"));
        let avx512 = has!("avx512f") && has!("avx512vl") && has!("avx512dq");
        assert_eq!(detected() == Level::Avx512, avx512 && has!("avx2") && has!("fma"));
    }
}
