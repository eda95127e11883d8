//! Inertial force and power of the wing's mass (docs/model.md section 6).
//!
//! The wing mass is spread in proportion to area (`m_w / S` per unit area) on the pitching
//! axis. A strip point `p = r R_w^b yhat` (hinge fixed in `b`) has velocity `R (Omega x r yhat)`
//! and acceleration `R (Omega' x r yhat + Omega x (Omega x r yhat))`, with `Omega` the wing
//! frame's angular velocity in `w` and `Omega'` its time derivative.

use crate::frames::{M3, V3};

/// Right wing's inertial force on the body (b frame, N) and power supplied to it (W).
///
/// `s1 = sum c r dr`, `s2 = sum c r^2 dr` (moments of area, m^3 and m^4).
pub fn inertial(
    r_wb: &M3, omega: &V3, domega: &V3, wing_mass: f64, area: f64, s1: f64, s2: f64,
) -> (V3, f64) {
    let y = V3::new(0.0, 1.0, 0.0);
    let v_hat = omega.cross(&y);
    let a_hat = domega.cross(&y) + omega.cross(&v_hat);
    let sigma = wing_mass / area;
    let force = -(sigma * s1) * (r_wb * a_hat);
    let power = sigma * s2 * a_hat.dot(&v_hat);
    (force, power)
}
