//! The benchmarks' shared wing, body and kinematics: an illustrative hawkmoth-sized wing of
//! `n` strips (a smooth planform, pitching axis at the quarter chord) and Table S6-like
//! Fourier kinematics, the same in every Rust benchmark.
use mothbem::kinematics::Coeffs;
use mothbem::model::{BodyParams, Moth};
use mothbem::strips::StripTable;

/// The benchmark moth with `n` strips.
pub fn moth(n: usize) -> Moth {
    let big_r = 0.0483;
    let dr = big_r / n as f64;
    let r: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dr).collect();
    let c: Vec<f64> = r
        .iter()
        .map(|&x| {
            let s = x / big_r;
            0.03 * s.powf(0.7) * (1.0 - s).powf(0.45)
        })
        .collect();
    let e: Vec<f64> = c.iter().map(|c| c / 4.0).collect();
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

/// The benchmark kinematics (chi, beta, phi, theta, alpha, u, w).
pub fn coeffs() -> Coeffs {
    let mut c = [[0.0; 7]; 7];
    c[0] = [0.60, -0.0025, 0.0027, -0.0007, -0.0194, -0.0037, -0.0025];
    c[1] = [0.4741, 0.0021, -0.0033, 0.0007, 0.0211, 0.0037, 0.0030];
    c[2] = [0.3343, 0.9570, 0.0412, 0.0174, 0.0512, -0.0815, 0.0];
    c[3] = [0.0016, 0.0050, -0.0404, -0.0215, -0.0735, -0.0109, 0.0121];
    c[4] = [1.4739, -0.0141, -0.1376, -0.0183, -0.6555, -0.0785, -0.0404];
    c[5] = [1.7426, 0.0260, 0.0085, 0.0131, -0.0367, 0.0108, 0.0121];
    c[6] = [-0.2398, 0.1273, -0.0181, 0.0037, 0.0092, 0.0298, 0.0039];
    c
}
