//! The body's motion ([`Body`]): its derivatives against central differences, the pitch rate
//! against the kernel's own sampled-state path, the mirror symmetry of the lateral motion and
//! the roll against the side-slip it turns the airflow into.
use super::tests::{coeffs, kernel, moth, options, outputs, scales};
use super::*;
use crate::kinematics::{sample_fourier, CHI};
use crate::model::run;
use proptest::prelude::*;

const BODY_DIRECTIONS: [Body; 5] = [
    Body { v: 1.0, p: 0.0, q: 0.0, r: 0.0, roll: 0.0 },
    Body { v: 0.0, p: 1.0, q: 0.0, r: 0.0, roll: 0.0 },
    Body { v: 0.0, p: 0.0, q: 1.0, r: 0.0, roll: 0.0 },
    Body { v: 0.0, p: 0.0, q: 0.0, r: 1.0, roll: 0.0 },
    Body { v: 0.0, p: 0.0, q: 0.0, r: 0.0, roll: 1.0 },
];

fn point(p: &[f64; 8], n: f64, body: Body) -> Point {
    Point { coeffs: coeffs(p), n, beta_r: 0.05, k_l: 1.1, k_d: 0.9, body }
}

fn f64_values(m: &Moth, pt: &Point, o: &Options) -> [f64; N_OUT] {
    values(m, pt, 64, &Constants::default(), o, true).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]
    #[test]
    fn body_derivatives_match_central_differences(p in proptest::array::uniform8(-0.2f64..0.2),
                                                  n in 20.0f64..35.0, which in 0usize..5,
                                                  motion in proptest::array::uniform5(-0.4f64..0.4),
                                                  lateral in proptest::bool::ANY) {
        let m = moth(30);
        let mut b = Body::from_array(motion);
        if !lateral {
            b = Body { q: b.q, ..Body::default() };
        }
        let pt = point(&p, n, b);
        let o = options(which);
        let dirs: Vec<Direction> =
            BODY_DIRECTIONS.iter().map(|d| Direction { body: *d, ..Direction::default() }).collect();
        let jac = jacobian(&m, &pt, &dirs, 64, &Constants::default(), &o, true, true).unwrap();
        let base = f64_values(&m, &pt, &o);
        let sc = scales(&base);
        for q in 0..N_OUT {
            let tol = 1e-12 * sc[q];
            prop_assert!((jac.value[q] - base[q]).abs() <= tol || (base[q].is_nan() && jac.value[q].is_nan()),
                         "{}: {} vs {}", OUTPUTS[q], jac.value[q], base[q]);
        }
        let mut checked = 0;
        for (j, d) in BODY_DIRECTIONS.iter().enumerate() {
            let (at0, moth_ref, o_ref) = (&pt, &m, &o);
            let at = move |h: f64| {
                let mut q: Point = *at0;
                let x0 = q.body.to_array();
                let x: [f64; 5] = std::array::from_fn(|k| x0[k] + h * d.to_array()[k]);
                q.body = Body::from_array(x);
                f64_values(moth_ref, &q, o_ref)
            };
            let fd = |h: f64| -> [f64; N_OUT] {
                let (hi, lo) = (at(h), at(-h));
                std::array::from_fn(|q| (hi[q] - lo[q]) / (2.0 * h))
            };
            let (coarse, fine) = (fd(1e-5), fd(2.5e-6));
            for q in 0..N_OUT {
                // A kink nearby (a strip's flow crossing its plate's normal): no derivative.
                if !fine[q].is_finite() || (coarse[q] - fine[q]).abs() > 1e-7 * sc[q] {
                    continue;
                }
                prop_assert!((jac.d[j][q] - fine[q]).abs() <= 1e-6 * sc[q],
                             "d/d{}: {}: {} vs {}", Body::NAMES[j], OUTPUTS[q], jac.d[j][q], fine[q]);
                checked += 1;
            }
        }
        prop_assert!(checked >= 5 * 12, "only {checked} derivatives compared");
    }

    /// A pitch rate `q` is the kernel's own sampled states with `chi' + q` and `beta' - q`
    /// (the stroke plane turning with the body): an independent path through the fast kernel.
    #[test]
    fn pitch_rate_is_the_kernels_turned_stroke_plane(p in proptest::array::uniform8(-0.2f64..0.2),
                                                     q in -3.0f64..3.0, which in 0usize..5) {
        let m = moth(30);
        let o = options(which);
        let pt = point(&p, 25.0, Body { q, ..Body::default() });
        let mut st = sample_fourier(&pt.coeffs, pt.n, pt.beta_r, 64);
        let n = st.n;
        for i in 0..n {
            st.data[(CHI * 3 + 1) * n + i] += q;
            st.data[(BETA * 3 + 1) * n + i] -= q;
        }
        let want = outputs(&run(&m, &st, pt.k_l, pt.k_d, &Constants::default(), &o, true, |_, _| {}).unwrap());
        let got = f64_values(&m, &pt, &o);
        let sc = scales(&want);
        for k in 0..N_OUT {
            prop_assert!((got[k] - want[k]).abs() <= 1e-11 * sc[k], "{}: {} vs {}", OUTPUTS[k], got[k], want[k]);
        }
    }

    /// Mirror symmetry: side-slip, roll rate and yaw rate of the opposite sign give the same
    /// longitudinal loads and the opposite lateral ones.
    #[test]
    fn lateral_motion_is_mirror_symmetric(p in proptest::array::uniform8(-0.2f64..0.2),
                                          motion in proptest::array::uniform3(-0.5f64..0.5), which in 0usize..5) {
        let m = moth(30);
        let o = options(which);
        let [v, pr, r] = motion;
        let plus = f64_values(&m, &point(&p, 25.0, Body { v, p: pr, r, ..Body::default() }), &o);
        let minus = f64_values(&m, &point(&p, 25.0, Body { v: -v, p: -pr, r: -r, ..Body::default() }), &o);
        let sc = scales(&plus);
        // F_y, M_x, M_z, F_inertial_y, F_body_y change sign; the rest stay.
        let odd = [1, 3, 5, 7, 10];
        for k in 0..N_OUT {
            let want = if odd.contains(&k) { -minus[k] } else { minus[k] };
            prop_assert!((plus[k] - want).abs() <= 1e-12 * sc[k] || (plus[k].is_nan() && want.is_nan()),
                         "{}: {} vs {}", OUTPUTS[k], plus[k], want);
        }
    }
}

/// Kinematics with the body's pitch and speeds constant over the wingstroke (so that a roll
/// turns only the airflow, not `chi'`).
fn steady_body(w: f64) -> Coeffs {
    let mut c = coeffs(&[0.0; 8]);
    c[CHI] = [0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    c[U] = [1.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    c[W] = [w, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    c
}

/// A roll by `a` at vertical speed `w` is, in the rolled frame, a side-slip `w sin a` and a
/// vertical speed `w cos a`, and the loads turn back with `Rx(a)`.
#[test]
fn roll_turns_the_airflow_into_side_slip() {
    let m = moth(30);
    for which in 0..5 {
        let o = options(which);
        for (a, w) in [(0.3, 0.4), (-0.7, -0.25), (1.1, 0.6)] {
            let base = Point {
                coeffs: steady_body(w),
                n: 25.0,
                beta_r: 0.05,
                k_l: 1.1,
                k_d: 0.9,
                body: Body::default(),
            };
            let rolled =
                f64_values(&m, &Point { body: Body { roll: a, ..Body::default() }, ..base }, &o);
            let mut c = steady_body(w * a.cos());
            c[U][0] = 1.2;
            let slip =
                Point { coeffs: c, body: Body { v: w * a.sin(), ..Body::default() }, ..base };
            let f = f64_values(&m, &slip, &o);
            let turn = |i: usize| -> [f64; 3] {
                let (s, co) = a.sin_cos();
                [f[i], co * f[i + 1] - s * f[i + 2], s * f[i + 1] + co * f[i + 2]]
            };
            let sc = scales(&f);
            for i in [0, 3, 6, 9] {
                let want = turn(i);
                for k in 0..3 {
                    assert!(
                        (rolled[i + k] - want[k]).abs() <= 1e-12 * sc[i + k],
                        "options {which}, roll {a}: {}: {} vs {}",
                        OUTPUTS[i + k],
                        rolled[i + k],
                        want[k]
                    );
                }
            }
        }
    }
}

/// With no lateral motion, the path that evaluates each wing in its own airflow (taken when a
/// direction is lateral) gives the mirror rule's values, and both the kernel's.
#[test]
fn both_wings_path_agrees_with_the_mirror_rule() {
    let m = moth(30);
    let mut worst: f64 = 0.0;
    for which in 0..5 {
        let o = options(which);
        let pt = point(&[0.05, -0.1, 0.1, 0.0, 0.1, 0.2, -0.1, 0.05], 26.0, Body::default());
        let mirror = f64_values(&m, &pt, &o);
        let lateral =
            Direction { body: Body { v: 1.0, ..Body::default() }, ..Direction::default() };
        let both =
            jacobian(&m, &pt, &[lateral], 64, &Constants::default(), &o, true, true).unwrap();
        let fast = outputs(&kernel(&m, &pt, 64, &o));
        let sc = scales(&mirror);
        for k in 0..N_OUT {
            if mirror[k].is_nan() {
                continue;
            }
            let d = (both.value[k] - mirror[k]).abs() / sc[k];
            worst = worst.max(d);
            assert!(
                d <= 1e-13,
                "options {which}: {}: {} vs {}",
                OUTPUTS[k],
                both.value[k],
                mirror[k]
            );
            assert!((fast[k] - mirror[k]).abs() <= 1e-11 * sc[k], "{}", OUTPUTS[k]);
        }
    }
    println!("both-wings path vs mirror rule: largest difference {worst:.2e} of scale");
}

/// A non-finite body motion is refused, naming the component.
#[test]
fn non_finite_motion_is_refused() {
    let m = moth(10);
    let pt = point(&[0.0; 8], 25.0, Body { r: f64::NAN, ..Body::default() });
    let d = [Direction { n: 1.0, ..Direction::default() }];
    let e = jacobian(&m, &pt, &d, 32, &Constants::default(), &Options::default(), true, true);
    assert!(format!("{:?}", e.unwrap_err()).contains("r must be finite"));
}

/// The instantaneous loads at sampled states: their means are the generic means at the same
/// body motion (lateral and not), and with no motion each sample is the fast kernel's.
#[test]
fn sample_loads_average_to_the_means_and_match_the_kernels_series() {
    let m = moth(30);
    let o = options(0);
    let c = Constants::default();
    let p = [0.05, -0.1, 0.1, 0.0, 0.1, 0.2, -0.1, 0.05];
    for b in [Body::default(), Body { v: 0.3, p: -2.0, q: 1.0, r: 3.0, roll: 0.2 }] {
        let pt = point(&p, 26.0, b);
        let st = sample_fourier(&pt.coeffs, pt.n, pt.beta_r, 64);
        let rows = sample_loads(&m, &st, &vec![b; 64], pt.k_l, pt.k_d, &c, &o).unwrap();
        let want = f64_values(&m, &pt, &o);
        let sc = scales(&want);
        for k in 0..12 {
            let mean = rows.iter().map(|r| r[k]).sum::<f64>() / 64.0;
            assert!(
                (mean - want[k]).abs() <= 1e-11 * sc[k],
                "{b:?}: {}: {mean} vs {}",
                OUTPUTS[k],
                want[k]
            );
        }
        if b == Body::default() {
            let (s, _) =
                crate::model::evaluate_with(&m, &st, pt.k_l, pt.k_d, &c, &o, false).unwrap();
            for (i, r) in rows.iter().enumerate() {
                for k in 0..3 {
                    let j = 3 * i + k;
                    let f = s.f_tra[j] + s.f_rot[j] + s.f_adm[j];
                    let mo = s.m_tra[j] + s.m_rot[j] + s.m_adm[j];
                    assert!(
                        (r[k] - f).abs() <= 1e-11 * sc[k],
                        "sample {i}: F[{k}] {} vs {f}",
                        r[k]
                    );
                    assert!(
                        (r[3 + k] - mo).abs() <= 1e-11 * sc[3 + k],
                        "sample {i}: M[{k}] {} vs {mo}",
                        r[3 + k]
                    );
                    assert!(
                        (r[6 + k] - s.f_inr[j]).abs() <= 1e-11 * sc[6 + k],
                        "sample {i}: F_inr[{k}]"
                    );
                    assert!(
                        (r[9 + k] - s.f_body[j]).abs() <= 1e-11 * sc[9 + k],
                        "sample {i}: F_body[{k}]"
                    );
                }
            }
        }
    }
    let st = sample_fourier(&coeffs(&p), 26.0, 0.05, 8);
    let e = sample_loads(&m, &st, &[Body::default(); 7], 1.0, 1.0, &c, &o).unwrap_err();
    assert!(format!("{e:?}").contains("body has 7 samples"));
}
