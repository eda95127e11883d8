//! The coefficient set: the fast and general polar paths agree, the term decomposition sums
//! to the evaluation, the rotational damping matches a chordwise quadrature.
use super::*;
use crate::aero::{Plate, Polar};
use crate::frames::{rx_sc, ry_sc, rz_sc, M3};
use crate::inertia;
use crate::kinematics::{sample_fourier, Coeffs};
use proptest::prelude::*;
use std::f64::consts::PI;

fn moth(n: usize, hinge: (f64, f64)) -> Moth {
    let dr = 0.05 / n as f64;
    let r: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dr).collect();
    let c: Vec<f64> = r.iter().map(|x| (0.02 * (1.0 - 15.0 * x * x)).max(0.0)).collect();
    let e: Vec<f64> = c.iter().zip(&r).map(|(c, x)| c * (0.2 + 3.0 * x)).collect();
    let tab = StripTable::new(&r, &c, &e, &vec![dr; n]).unwrap();
    Moth::new(
        tab,
        BodyParams {
            mass: 1.5e-3,
            wing_mass: 4e-5,
            length: 0.04,
            hinge_x: hinge.0,
            hinge_z: hinge.1,
        },
    )
    .unwrap()
}

fn kin(p: &[f64; 8]) -> Coeffs {
    let mut c = [[0.0; 7]; 7];
    c[0][0] = p[0]; // chi
    c[1][0] = p[1]; // beta
    c[1][1] = 0.05;
    c[2] = [0.1, 1.0, 0.05, 0.02, p[2], 0.03, 0.0]; // phi
    c[3] = [0.02, 0.05, 0.1, 0.0, 0.0, 0.0, 0.02]; // theta
    c[4] = [1.5, p[3], 0.1, 0.05, p[4], 0.05, 0.0]; // alpha
    c[5][0] = p[5]; // u
    c[6][0] = p[6];
    c[6][1] = p[7];
    c
}

fn dickinson() -> Aero {
    let (lift, drag) = Polar::dickinson();
    Aero { lift, drag, ..Aero::default() }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn dickinson_basis_reproduces_the_published_polars() {
    let ae = dickinson();
    for i in 0..=90 {
        let a = (i as f64).to_radians();
        let deg = i as f64;
        let cl = 0.225 + 1.58 * (2.13 * deg - 7.20).to_radians().sin();
        let cd = 1.92 - 1.55 * (2.04 * deg - 9.82).to_radians().cos();
        assert!((ae.lift.eval(a.cos(), a.sin()) - cl).abs() < 1e-13);
        assert!((ae.drag.eval(a.cos(), a.sin()) - cd).abs() < 1e-13);
    }
}

proptest! {
    #[test]
    fn general_path_with_the_si_polars_matches_the_fast_path(p in proptest::array::uniform8(-0.6f64..0.6),
                                                              kl in 0.5f64..2.0, kd in 0.5f64..2.0) {
        let m = moth(37, (0.002, -0.001));
        let st = sample_fourier(&kin(&p), 25.0, 0.03, 64);
        let fast = Options::default();
        // The same polars written with an unused sin(w a) term: the general path runs.
        let mut general = Options::default();
        general.aero.lift.coef[4] = 1e-300;
        prop_assert!(!general.aero.polars_are_manduca());
        let (a, _) = evaluate(&m, &st, kl, kd, &Constants::default(), &fast).unwrap();
        let (b, _) = evaluate(&m, &st, kl, kd, &Constants::default(), &general).unwrap();
        // (The vector loops' |V| differs from the portable loop's by an ulp: rotational too.)
        for (x, y) in [(&a.f_tra, &b.f_tra), (&a.m_tra, &b.m_tra), (&a.f_rot, &b.f_rot), (&a.m_rot, &b.m_rot)] {
            let scale = max_abs(x);
            for (u, v) in x.iter().zip(y.iter()) {
                prop_assert!((u - v).abs() <= 1e-12 * scale, "{u} vs {v}");
            }
        }
        prop_assert_eq!(&a.f_adm, &b.f_adm);
    }

    #[test]
    fn term_forces_sum_to_the_evaluation(p in proptest::array::uniform8(-0.6f64..0.6), coef in proptest::array::uniform12(-2.0f64..2.0),
                                         scales in proptest::array::uniform4(0.0f64..2.0), wl in 1.0f64..3.0, wd in 1.0f64..3.0,
                                         wagner in proptest::option::of(0.5f64..3.0), exact in proptest::bool::ANY) {
        let m = moth(29, (0.003, 0.001));
        let st = sample_fourier(&kin(&p), 30.0, -0.02, 48);
        let mut o = Options::default();
        if exact {
            o.pitch_rate = PitchRate::Exact;
            o.added_mass = AddedMassPitch::AsPrinted;
        }
        o.aero = Aero {
            lift: Polar { coef: coef[..6].try_into().unwrap(), w: wl },
            drag: Polar { coef: coef[6..].try_into().unwrap(), w: wd },
            rotational: scales[0],
            am_translational: scales[1],
            am_pitch: scales[2],
            rotational_drag: scales[3],
            wagner,
        };
        for ae in [o.aero, dickinson(), Aero::default()] {
            let o = Options { aero: ae, ..o };
            let (s, _) = evaluate(&m, &st, 1.3, 0.7, &Constants::default(), &o).unwrap();
            let t = term_series(&m, &st, 1.3, 0.7, &Constants::default(), &o).unwrap();
            let v = ae.term_values();
            for (total, parts, what) in [(&s, &t.force, "force"), (&s, &t.moment, "moment")] {
                let want: Vec<f64> = if what == "force" {
                    (0..3 * st.n).map(|j| total.f_tra[j] + total.f_rot[j] + total.f_adm[j]).collect()
                } else {
                    (0..3 * st.n).map(|j| total.m_tra[j] + total.m_rot[j] + total.m_adm[j]).collect()
                };
                let scale = max_abs(&want);
                for j in 0..3 * st.n {
                    let got: f64 = (0..N_TERMS).map(|k| v[k] * parts[k * 3 * st.n + j]).sum();
                    // sixteen terms, some cancelling: a few 1e-12 of the largest force
                    prop_assert!((got - want[j]).abs() <= 1e-11 * scale, "{what} {j}: {got} vs {}", want[j]);
                }
            }
        }
    }
}

/// The wing's frame, motion and airflow at one instant (wing frame unless noted), built with
/// matrix products as the SI writes them: the oracle of [`crate::wing::geom`]'s row form.
struct WingState {
    /// `R_w^b`.
    r: M3,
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
    /// Pitching rate and its derivative; `sin`, `cos` of alpha.
    ah1: f64,
    ah2: f64,
    sa: f64,
    ca: f64,
}

fn wing_state(cx: &Ctx, s: &State) -> WingState {
    let bd = &cx.moth.body;
    let y = V3::new(0.0, 1.0, 0.0);
    // R_w^b = Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta) (frames::r_wb), from one sin_cos each.
    let (sb, cb) = s.beta.sin_cos();
    let (st, ct) = s.theta.sin_cos();
    let r: M3 = rx_sc(cx.sc_br) * ry_sc((-sb, cb)) * rz_sc(s.phi.sin_cos()) * rx_sc((st, ct));
    let rt = r.transpose();

    // Angular velocity of the wing frame relative to b, in w: stroke-plane rotation
    // (-beta' about Rx(beta_r) y) plus sweep and deviation; and its time derivative.
    let om_a_w = rt * (-s.dbeta * (rx_sc(cx.sc_br) * V3::new(0.0, 1.0, 0.0)));
    let om_b_w = V3::new(s.dtheta, s.dphi * st, s.dphi * ct);
    let omega = om_a_w + om_b_w;
    let dom_a_w =
        rt * (-s.ddbeta * (rx_sc(cx.sc_br) * V3::new(0.0, 1.0, 0.0))) - omega.cross(&om_a_w);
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
    WingState { r, l1_w, a_full, b_full, a, b, plate, n_w, b_w, ah1, ah2, sa, ca }
}

/// One sample the old way, as an independent reference for [`step`]: the wing state from
/// rotation-matrix products ([`wing_state`]), the separate strip and profile loops of the
/// literal formulas, `inertia::inertial` with the full matrix, libm's sin, cos and atan2.
fn reference_sample(cx: &Ctx, i: usize, s: &State) -> SampleOut {
    let tab = &cx.moth.strips;
    let bd = &cx.moth.body;
    let ws = wing_state(cx, s);
    let (a, b, n_w, b_w) = (ws.a, ws.b, ws.n_w, ws.b_w);
    let rho = cx.c.rho;
    let h = 0.5 * rho;
    let mut sc = aero::Scratch::new(tab);
    let sm = aero::strip_sums_polar(
        tab,
        a.into(),
        b.into(),
        &ws.plate,
        &cx.o.aero,
        cx.k_l_at(i),
        cx.k_d,
        &mut sc,
    );
    let ae = &cx.o.aero;
    let f_tra = h * (n_w * sm.tn0 + a * sm.tv0 + b * sm.tv1);
    let r_tra = h * (n_w * sm.tn1 + a * sm.tv1 + b * sm.tv2);
    let d_tra = h * (n_w * sm.tnd + a * sm.tvd + b * sm.tvrd);
    let kr = rho * ws.ah1 * ae.rotational;
    let kd = -0.5 * rho * ae.rotational_drag * ws.ah1.abs() * ws.ah1;
    let f_rot = n_w * (kr * sm.rot0 + kd * tab.rdamp[0]);
    let r_rot = n_w * (kr * sm.rot1 + kd * tab.rdamp[1]);
    let h_rot = n_w * (kr * sm.roth + kd * tab.rdamp[2]);
    let pterm = s.ddphi * ws.sa + s.dphi * ws.ah1 * ws.ca;
    let (k0, k1, kh) = aero::added_mass_sums(
        tab,
        pterm * ae.am_translational,
        ws.ah2 * ae.am_pitch,
        cx.o.added_mass,
    );
    let ka = -PI * rho / 4.0;
    let (f_adm, r_adm, h_adm) = (n_w * (ka * k0), n_w * (ka * k1), n_w * (ka * kh));
    let y = V3::new(0.0, 1.0, 0.0);
    let mom = |f: V3, rf: V3, df: V3| ws.l1_w.cross(&f) + y.cross(&rf) + b_w.cross(&df);
    let r = ws.r;
    let rt = r.transpose();
    // the angular velocity and its derivative from the matrices, as the SI writes them
    let rx_br = rx_sc(cx.sc_br);
    let om_a = rt * (-s.dbeta * (rx_br * y));
    let omega = om_a + V3::new(s.dtheta, s.dphi * s.theta.sin(), s.dphi * s.theta.cos());
    let domega = rt * (-s.ddbeta * (rx_br * y)) - omega.cross(&om_a)
        + V3::new(
            s.ddtheta,
            s.ddphi * s.theta.sin() + s.dphi * s.dtheta * s.theta.cos(),
            s.ddphi * s.theta.cos() - s.dphi * s.dtheta * s.theta.sin(),
        );
    let (fi, pi_) = inertia::inertial(&r, &omega, &domega, bd.wing_mass, tab.area, tab.s1, tab.s2);
    let v2 = ws.a_full + ws.b_full * tab.r2;
    let (mut p_pro_unit, mut f_pro_z_unit) = (0.0, 0.0);
    if let (true, Some(vi)) = (cx.with_power, cx.v_ind) {
        let g_w = rt * V3::new(0.0, 0.0, 1.0);
        let ar = ws.a_full + g_w * vi;
        let (p3, q0, q1) = aero::profile_sums(tab, ar.into(), ws.b_full.into(), &mut sc);
        p_pro_unit = 2.0 * h * p3;
        f_pro_z_unit = 2.0 * h * (q0 * ar.dot(&g_w) + q1 * ws.b_full.dot(&g_w));
    }
    let chi_e = power::body_angle_of_attack(s.chi, s.u, s.w);
    let f_body = V3::from(power::body_drag(rho, chi_e, bd.length, cx.width, s.u, s.w));
    SampleOut {
        f_tra: both_wings_force(&(r * f_tra)),
        f_rot: both_wings_force(&(r * f_rot)),
        f_adm: both_wings_force(&(r * f_adm)),
        m_tra: both_wings_moment(&(r * mom(f_tra, r_tra, d_tra))),
        m_rot: both_wings_moment(&(r * mom(f_rot, r_rot, h_rot))),
        m_adm: both_wings_moment(&(r * mom(f_adm, r_adm, h_adm))),
        f_inr: both_wings_force(&fi),
        p_inr: 2.0 * pi_,
        p_pro_unit,
        f_pro_z_unit,
        p_par: power::parasite_power(rho, chi_e, bd.length, cx.width, s.u, s.w),
        f_body,
        chi_e,
        v_r2: v2.norm(),
        cos_alpha_e_r2: (-b_w.dot(&v2) / v2.norm()).clamp(-1.0, 1.0),
    }
}

proptest! {
    /// Every per-sample output of the evaluation (the blocked sample loop, the lanes strip
    /// loop, a partial last block) against [`reference_sample`], for random kinematics
    /// with a rolled stroke plane and forward flight, every model switch, rotational damping
    /// and Wagner on or off: within 1e-12 of each output's scale over the wingstroke.
    #[test]
    fn every_sample_output_matches_the_matrix_formulation(p in proptest::array::uniform8(-0.6f64..0.6), beta_r in -0.3f64..0.3,
                                                           exact in proptest::bool::ANY, removed in proptest::bool::ANY,
                                                           printed in proptest::bool::ANY, damping in 0.0f64..2.0,
                                                           wagner in proptest::option::of(0.5f64..3.0), n in 8usize..40,
                                                           n_samples in 1usize..50) {
        // any sample count: a last block of 1 to 8 samples, and wingstrokes shorter than one
        let m = moth(n, (0.003, -0.002));
        let st = sample_fourier(&kin(&p), 27.0, beta_r, n_samples);
        let o = Options {
            added_mass: if printed { AddedMassPitch::AsPrinted } else { AddedMassPitch::PotentialFlow },
            pitch_rate: if exact { PitchRate::Exact } else { PitchRate::Planar },
            spanwise: if removed { Spanwise::Removed } else { Spanwise::Kept },
            aero: Aero { rotational_drag: damping, wagner, ..Aero::default() },
        };
        let c = Constants::default();
        let cx = Ctx::with_wagner(&m, &st, 1.2, 0.8, &c, &o, true).unwrap();
        let mut got = Vec::new();
        run(&m, &st, 1.2, 0.8, &c, &o, true, |_, out| got.push(*out)).unwrap();
        prop_assert_eq!(got.len(), st.n);
        let want: Vec<SampleOut> = (0..st.n).map(|i| reference_sample(&cx, i, &st.at(i))).collect();
        type Field = fn(&SampleOut) -> Vec<f64>;
        let fields: [(&str, Field); 15] = [
            ("f_tra", |o| o.f_tra.as_slice().to_vec()),
            ("f_rot", |o| o.f_rot.as_slice().to_vec()),
            ("f_adm", |o| o.f_adm.as_slice().to_vec()),
            ("m_tra", |o| o.m_tra.as_slice().to_vec()),
            ("m_rot", |o| o.m_rot.as_slice().to_vec()),
            ("m_adm", |o| o.m_adm.as_slice().to_vec()),
            ("f_inr", |o| o.f_inr.as_slice().to_vec()),
            ("p_inr", |o| vec![o.p_inr]),
            ("p_pro_unit", |o| vec![o.p_pro_unit]),
            ("f_pro_z_unit", |o| vec![o.f_pro_z_unit]),
            ("p_par", |o| vec![o.p_par]),
            ("f_body", |o| o.f_body.as_slice().to_vec()),
            ("chi_e", |o| vec![o.chi_e]),
            ("v_r2", |o| vec![o.v_r2]),
            ("cos_alpha_e_r2", |o| vec![o.cos_alpha_e_r2]),
        ];
        for (name, f) in fields {
            let scale = want.iter().flat_map(f).fold(1e-300f64, |a, x| a.max(x.abs()));
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                for (x, y) in f(g).iter().zip(f(w).iter()) {
                    prop_assert!((x - y).abs() <= 1e-12 * scale, "{name} at sample {i}: {x} vs {y} (scale {scale})");
                }
            }
        }
    }
}

proptest! {
    /// The Wagner factors' scale slopes against central differences of the factors.
    #[test]
    fn wagner_scale_slopes_match_differences(p in proptest::array::uniform8(-0.6f64..0.6), scale in 0.5f64..3.0) {
        let m = moth(31, (0.002, 0.001));
        let st = sample_fourier(&kin(&p), 27.0, 0.0, 40);
        let o = Options::default();
        let cx = Ctx::new(&m, &st, 1.0, 1.0, &Constants::default(), &o, false).unwrap();
        let slope = wagner_scale_slopes(&cx, &st, scale);
        let h = 1e-6 * scale;
        let (hi, lo) = (wagner_factors(&cx, &st, scale + h), wagner_factors(&cx, &st, scale - h));
        let w = wagner_factors(&cx, &st, scale);
        for i in 0..st.n {
            let fd = (hi[i] - lo[i]) / (2.0 * h) / w[i];
            prop_assert!((slope[i] - fd).abs() <= 1e-7 * (1.0 + fd.abs()), "{i}: {} vs {fd}", slope[i]);
        }
    }
}

#[test]
fn rotational_damping_matches_a_chordwise_quadrature() {
    // One strip, pitching only: the damping force per strip against a midpoint sum over the chord.
    for (c, e) in [(0.01, 0.0025), (0.01, -0.002), (0.01, 0.013), (0.02, 0.01)] {
        let (i2, i3) = crate::strips::damping_integrals(c, e);
        let k = 200_000;
        let dx = c / k as f64;
        let (mut q2, mut q3) = (0.0, 0.0);
        for j in 0..k {
            let x = e - c + (j as f64 + 0.5) * dx;
            q2 += x.abs() * x * dx;
            q3 += x.abs() * x * x * dx;
        }
        assert!((i2 - q2).abs() <= 1e-9 * c.powi(3), "{i2} vs {q2}");
        assert!((i3 - q3).abs() <= 1e-9 * c.powi(4), "{i3} vs {q3}");
    }
}

#[test]
fn defaults_are_the_manduca_fast_path_and_bitwise_unchanged_by_unit_scales() {
    let m = moth(40, (0.002, 0.0));
    let st = sample_fourier(&kin(&[0.3, 0.2, 0.1, 0.1, -0.2, 1.0, 0.1, 0.05]), 25.0, 0.0, 32);
    let o = Options::default();
    assert!(o.aero.polars_are_manduca());
    let (a, _) = evaluate(&m, &st, 1.1, 0.9, &Constants::default(), &o).unwrap();
    // Wagner with an enormous time scale leaves Phi at 1 - 0.165 - 0.335 = 0.5 near reversal.
    let w = Options { aero: Aero { wagner: Some(1e12), ..Aero::default() }, ..o };
    let (b, _) = evaluate(&m, &st, 1.1, 0.9, &Constants::default(), &w).unwrap();
    assert_ne!(a.f_tra, b.f_tra);
    assert_eq!(a.f_rot, b.f_rot);
}

/// The means of every field of a [`Summary`] the sums give, in one row.
fn mean_row(m: &Summary) -> Vec<f64> {
    let mut v = Vec::new();
    for x in [m.f_tra, m.f_rot, m.f_adm, m.m_tra, m.m_rot, m.m_adm, m.f_inr, m.f_body] {
        v.extend_from_slice(x.as_slice());
    }
    v.extend_from_slice(&[m.p_inr, m.p_inr_abs, m.p_par, m.p_pro, m.v_mean_r2]);
    v
}

#[test]
fn the_samples_two_parts_give_the_plain_sum_on_one_thread_or_two() {
    let moth = moth(24, (0.004, -0.002));
    let (c, o) = (Constants::default(), Options::default());
    for n in [1, 7, 8, 9, 16, 17, 33, 100, 512] {
        let st = sample_fourier(&kin(&[0.1, 0.2, 0.03, 0.1, 0.05, 1.2, 0.1, 0.2]), 25.0, 0.03, n);
        let mut ws = Workspace::new(&moth);
        // the plain sum, in sample order, of the per-sample outputs the sink sees
        let mut plain = SampleOut::default();
        let mut seen = Vec::new();
        let serial = run_in(&moth, &st, 1.1, 0.9, &c, &o, true, &mut ws, |i, s| {
            seen.push(i);
            for (a, b) in [
                (&mut plain.f_tra, s.f_tra),
                (&mut plain.m_tra, s.m_tra),
                (&mut plain.f_rot, s.f_rot),
            ] {
                *a += b;
            }
            plain.p_par += s.p_par;
        })
        .unwrap();
        assert_eq!(seen, (0..n).collect::<Vec<_>>(), "the sink sees every sample in order");
        let inv = 1.0 / n as f64;
        for (got, want) in [
            (serial.f_tra, plain.f_tra * inv),
            (serial.m_tra, plain.m_tra * inv),
            (serial.f_rot, plain.f_rot * inv),
        ] {
            assert!(
                (got - want).norm() <= 1e-13 * want.norm().max(1e-30),
                "n {n}: {got} vs {want}"
            );
        }
        assert!((serial.p_par - plain.p_par * inv).abs() <= 1e-13 * serial.p_par.abs());
        let par = run_means_in(&moth, &st, 1.1, 0.9, &c, &o, true, &mut ws, true).unwrap();
        for (a, b) in mean_row(&serial).iter().zip(mean_row(&par)) {
            assert!((a - b).abs() <= 1e-15 * a.abs(), "n {n}: serial {a} vs two threads {b}");
        }
    }
    for n in [1, 8, 15] {
        assert_eq!(sample::split_point(n), n);
    }
    for (n, h) in [(16, 8), (17, 16), (33, 24), (512, 256)] {
        assert_eq!(sample::split_point(n), h, "n {n}");
    }
}
