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

/// [`inertial`] given only the rows `r0`, `r2` of `R_w^b`: the force's body x and z components
/// (the y component cancels between the wings) and the power, `(f_x, f_z, power)`.
#[inline]
pub fn inertial_rows(
    r0: &V3, r2: &V3, omega: &V3, domega: &V3, wing_mass: f64, area: f64, s1: f64, s2: f64,
) -> (f64, f64, f64) {
    // Omega x y = (-Omega_z, 0, Omega_x)
    let v_hat = V3::new(-omega.z, 0.0, omega.x);
    let a_hat = V3::new(-domega.z, 0.0, domega.x) + omega.cross(&v_hat);
    let sigma = wing_mass / area;
    let k = -(sigma * s1);
    (k * r0.dot(&a_hat), k * r2.dot(&a_hat), sigma * s2 * a_hat.dot(&v_hat))
}
