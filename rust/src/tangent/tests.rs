//! The generic evaluation on f64 against the kernel; its derivatives against central
//! differences of the kernel.
use super::*;
use crate::aero::Aero;
use crate::aero::Polar;
use crate::kinematics::sample_fourier;
use crate::model::{run, BodyParams, Summary};
use crate::strips::StripTable;
use proptest::prelude::*;

pub(super) fn moth(n: usize) -> Moth {
    let big_r = 0.048;
    let dr = big_r / n as f64;
    let r: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dr).collect();
    let c: Vec<f64> =
        r.iter().map(|&x| 0.03 * (x / big_r).powf(0.7) * (1.0 - x / big_r).powf(0.45)).collect();
    let e: Vec<f64> = c.iter().zip(&r).map(|(c, x)| c * (0.2 + 3.0 * x)).collect();
    let tab = StripTable::new(&r, &c, &e, &vec![dr; n]).unwrap();
    Moth::new(
        tab,
        BodyParams {
            mass: 1.57e-3,
            wing_mass: 4e-5,
            length: 0.0455,
            hinge_x: 0.005,
            hinge_z: -0.003,
        },
    )
    .unwrap()
}

/// Hawkmoth-like kinematics, perturbed by `p`.
pub(super) fn coeffs(p: &[f64; 8]) -> Coeffs {
    let mut c = [[0.0; 7]; 7];
    c[0] = [0.60 + p[0], -0.0025, 0.0027, -0.0007, -0.0194, -0.0037, -0.0025];
    c[1] = [0.4741 + p[1], 0.0021, -0.0033, 0.0007, 0.0211, 0.0037, 0.0030];
    c[2] = [0.3343, 0.9570 + p[2], 0.0412, 0.0174, 0.0512, -0.0815, 0.0];
    c[3] = [0.0016, 0.0050, -0.0404 + p[3], -0.0215, -0.0735, -0.0109, 0.0121];
    c[4] = [1.4739, -0.0141, -0.1376, -0.0183, -0.6555 + p[4], -0.0785, -0.0404];
    c[5] = [1.7426 * p[5], 0.0260, 0.0085, 0.0131, -0.0367, 0.0108, 0.0121];
    c[6] = [-0.2398 * p[6], 0.1273, -0.0181, 0.0037, 0.0092, 0.0298, 0.0039];
    c[1][4] += p[7];
    c
}

pub(super) fn options(which: usize) -> Options {
    let (lift, drag) = Polar::dickinson();
    let dickinson = Aero { lift, drag, ..Aero::default() };
    match which {
        0 => Options::default(),
        1 => Options::as_printed(),
        2 => Options {
            pitch_rate: PitchRate::Exact,
            spanwise: Spanwise::Removed,
            ..Options::default()
        },
        3 => Options { aero: dickinson, ..Options::default() },
        _ => Options {
            aero: Aero { rotational_drag: 1.5, wagner: Some(1.3), ..Aero::default() },
            ..Options::default()
        },
    }
}

pub(super) fn kernel(moth: &Moth, pt: &Point, n_samples: usize, o: &Options) -> Summary {
    let st = sample_fourier(&pt.coeffs, pt.n, pt.beta_r, n_samples);
    run(moth, &st, pt.k_l, pt.k_d, &Constants::default(), o, true, |_, _| {}).unwrap()
}

pub(super) fn outputs(s: &Summary) -> [f64; N_OUT] {
    let (f, m) = (s.force(), s.moment());
    [
        f.x, f.y, f.z, m.x, m.y, m.z, s.f_inr.x, s.f_inr.y, s.f_inr.z, s.f_body.x, s.f_body.y,
        s.f_body.z, s.p_inr, s.p_pro, s.p_ind, s.p_par, s.p_tot,
    ]
}

/// Each output's scale: forces by the largest force, moments by the largest moment, powers
/// by the largest power (components that vanish by symmetry are compared on that scale).
pub(super) fn scales(x: &[f64; N_OUT]) -> [f64; N_OUT] {
    let top = |r: std::ops::Range<usize>| x[r].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (f, m, p) = (top(0..3).max(top(6..12)), top(3..6), top(12..17));
    std::array::from_fn(|q| match q {
        3..=5 => m,
        12..=16 => p,
        _ => f,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn generic_evaluation_on_f64_is_the_kernels(p in proptest::array::uniform8(-0.3f64..0.3), n in 18.0f64..40.0,
                                                beta_r in -0.3f64..0.3, kl in 0.6f64..1.4, kd in 0.5f64..2.0, which in 0usize..5) {
        let m = moth(40);
        let pt = Point { coeffs: coeffs(&p), n, beta_r, k_l: kl, k_d: kd, body: Body::default() };
        let o = options(which);
        let want = outputs(&kernel(&m, &pt, 64, &o));
        let got = values(&m, &pt, 64, &Constants::default(), &o, true).unwrap();
        let sc = scales(&want);
        for q in 0..N_OUT {
            prop_assert!((got[q] - want[q]).abs() <= 1e-11 * sc[q], "{}: {} vs {}", OUTPUTS[q], got[q], want[q]);
        }
    }

    #[test]
    fn derivatives_match_central_differences_of_the_kernel(p in proptest::array::uniform8(-0.3f64..0.3), n in 18.0f64..40.0,
                                                           beta_r in -0.3f64..0.3, kl in 0.6f64..1.4, kd in 0.5f64..2.0,
                                                           which in 0usize..5, seed in proptest::array::uniform12(-1.0f64..1.0)) {
        let m = moth(40);
        let pt = Point { coeffs: coeffs(&p), n, beta_r, k_l: kl, k_d: kd, body: Body::default() };
        let o = options(which);
        // Five directions: n, beta_r, k_L and k_D together, and two random ones in the coefficients.
        let mut dirs = vec![
            Direction { n: 1.0, ..Direction::default() },
            Direction { beta_r: 1.0, ..Direction::default() },
            Direction { k_l: 1.0, k_d: -0.5, ..Direction::default() },
        ];
        for half in 0..2 {
            let mut d = Direction::default();
            for (j, s) in seed[6 * half..6 * half + 6].iter().enumerate() {
                d.coeffs[(j + 3 * half) % 5][j % 7] = 0.1 * s;
            }
            dirs.push(d);
        }
        let jac = jacobian(&m, &pt, &dirs, 64, &Constants::default(), &o, true, true).unwrap();
        // On the calling thread, and at every vector instruction set this CPU has: the same
        // chunks summed in the same order, the same operations, the same bits.
        // (The AVX-512 level's strip-sum gradients take the hardware's reciprocal square root,
        // refined: the same to a few ulp, not to the bit, as the other levels'.)
        use crate::simd::Level;
        let uses_512 = |l: Level| l == Level::Avx512;
        for (i, level) in crate::simd::available().into_iter().enumerate() {
            let exec = Exec { parallel: i % 2 == 0, level };
            let other = jacobian_with(&m, &pt, &dirs, 64, &Constants::default(), &o, true, exec).unwrap();
            let (a, b): (Vec<f64>, Vec<f64>) = other.value.iter().chain(other.d.iter().flatten())
                .zip(jac.value.iter().chain(jac.d.iter().flatten())).map(|(a, b)| (*a, *b)).unzip();
            if uses_512(level) == uses_512(crate::simd::active()) {
                prop_assert!(a.iter().zip(&b).all(|(a, b)| a.to_bits() == b.to_bits()), "level {:?}", level);
            } else {
                let scale = b.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
                prop_assert!(a.iter().zip(&b).all(|(a, b)| (a - b).abs() <= 1e-13 * scale || (a.is_nan() && b.is_nan())), "level {:?}", level);
            }
        }
        let alone = jacobian(&m, &pt, &dirs, 64, &Constants::default(), &o, true, false).unwrap();
        prop_assert!(alone.d.iter().flatten().zip(jac.d.iter().flatten()).all(|(a, b)| a.to_bits() == b.to_bits()));
        let base = outputs(&kernel(&m, &pt, 64, &o));
        let sc = scales(&base);
        let mut checked = 0;
        for (j, d) in dirs.iter().enumerate() {
            let h = 1e-5;
            let at = |s: f64| {
                let mut q = pt;
                for v in 0..7 {
                    for i in 0..7 {
                        q.coeffs[v][i] += s * d.coeffs[v][i];
                    }
                }
                q.n += s * d.n * pt.n;
                q.beta_r += s * d.beta_r;
                q.k_l += s * d.k_l;
                q.k_d += s * d.k_d;
                outputs(&kernel(&m, &q, 64, &o))
            };
            // the n direction was scaled by n in the differences
            let f = if d.n != 0.0 { pt.n } else { 1.0 };
            let fd = |h: f64| -> [f64; N_OUT] {
                let (hi, lo) = (at(h), at(-h));
                std::array::from_fn(|q| (hi[q] - lo[q]) / (2.0 * h * f))
            };
            let (coarse, fine) = (fd(h), fd(h / 4.0));
            for q in 0..N_OUT {
                // Where the two differences disagree, the model has a kink there (a strip's
                // lift changing sides as its flow crosses the plate's normal, a stroke
                // reversal passing a sample): no derivative to compare with.
                if (coarse[q] - fine[q]).abs() > 1e-7 * sc[q] {
                    continue;
                }
                prop_assert!((jac.d[j][q] - fine[q]).abs() <= 1e-6 * sc[q], "direction {j}, {}: {} vs {}", OUTPUTS[q], jac.d[j][q], fine[q]);
                checked += 1;
            }
        }
        prop_assert!(checked >= N_OUT * dirs.len() / 2, "only {checked} derivatives compared");
    }
}
