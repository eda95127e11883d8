//! Aerodynamic power (docs/model.md section 7): induced (Rankine-Froude with the SI's forward-flight
//! correction [38]-[39]), profile ([32]-[36]) and parasite ([41]-[47]).

/// Profile drag coefficient `7 / sqrt(Re)` [34].
pub fn cd_profile(reynolds: f64) -> f64 {
    7.0 / reynolds.sqrt()
}

/// Hover induced speed `sqrt(m g / (2 rho phi_pp R^2 cos beta_bar))` [39], or `None` where it
/// is undefined (no sweep, or a stroke plane at or beyond vertical).
pub fn induced_speed_hover(
    weight: f64, rho: f64, phi_pp: f64, length: f64, beta_mean: f64,
) -> Option<f64> {
    let cb = beta_mean.cos();
    if !(phi_pp > 0.0) || !(cb > 0.0) {
        return None;
    }
    Some((weight / (2.0 * rho * phi_pp * length * length * cb)).sqrt())
}

/// Induced speed in forward flight at body speed `vb` [38]:
/// `sqrt(-vb^2/2 + sqrt((k v0)^4 + vb^4/4))`.
pub fn induced_speed(v0: f64, k: f64, vb: f64) -> f64 {
    let kv = k * v0;
    let vb2 = vb * vb;
    (-vb2 / 2.0 + (kv.powi(4) + vb2 * vb2 / 4.0).sqrt()).max(0.0).sqrt()
}

/// Body angle of attack `chi + atan2(w, u)` [45], reflected into (-pi/2, pi/2].
pub fn body_angle_of_attack(chi: f64, u: f64, w: f64) -> f64 {
    reflect_body_angle(chi + w.atan2(u))
}

/// [`body_angle_of_attack`] from `chi + atan2(w, u)`: its reflection into (-pi/2, pi/2].
#[inline]
pub fn reflect_body_angle(ce: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    if ce > FRAC_PI_2 {
        PI - ce
    } else if ce < -FRAC_PI_2 {
        -PI - ce
    } else {
        ce
    }
}

/// `cos` of [`body_angle_of_attack`] from `sin chi`, `cos chi`: `|u cos chi - w sin chi| / |V_b|`
/// (the reflection into (-pi/2, pi/2] makes it non-negative); 1 at zero speed.
pub fn cos_body_angle_of_attack(sin_chi: f64, cos_chi: f64, u: f64, w: f64) -> f64 {
    let speed = (u * u + w * w).sqrt();
    // The quotient before the test: a select, which the kernel's sample loop vectorises.
    let c = (u * cos_chi - w * sin_chi).abs() / speed;
    if speed > 0.0 {
        c
    } else {
        1.0
    }
}

/// Body drag coefficient [43].
pub fn cd_body(chi_e: f64) -> f64 {
    0.977 * chi_e * chi_e + 0.1
}

/// Body lift coefficient [44].
pub fn cl_body(chi_e: f64) -> f64 {
    0.977 * chi_e * chi_e + 1.364 * chi_e
}

/// Body width from mass and length [47]: `sqrt(6 m_b / (pi l_b rho_b))`, m.
pub fn body_width(body_mass: f64, length: f64, rho_body: f64) -> f64 {
    (6.0 * body_mass / (std::f64::consts::PI * length * rho_body)).sqrt()
}

/// Body drag force `-1/2 rho C_D,b S_b |V_b| V_b` (N, body frame), `V_b = (u, 0, w)` the body's
/// velocity relative to the air, `S_b = pi/4 l_b w_b cos chi_e` [42], [46]. It acts at the COM.
pub fn body_drag(rho: f64, chi_e: f64, length: f64, width: f64, u: f64, w: f64) -> [f64; 3] {
    body_drag_with_cos(rho, chi_e, chi_e.cos(), length, width, u, w)
}

/// [`body_drag`] given `cos(chi_e)` as well (the kernel has it without a `cos` call:
/// see [`cos_body_angle_of_attack`]).
pub fn body_drag_with_cos(
    rho: f64, chi_e: f64, cos_chi_e: f64, length: f64, width: f64, u: f64, w: f64,
) -> [f64; 3] {
    let sb = std::f64::consts::PI / 4.0 * length * width * cos_chi_e;
    let q = 0.5 * rho * cd_body(chi_e) * sb * (u * u + w * w).sqrt();
    [-q * u, 0.0, -q * w]
}

/// Parasite power `F_D,b . V_b = 1/2 rho C_D,b S_b |V_b|^3` [41] (W), from [`body_drag`].
pub fn parasite_power(rho: f64, chi_e: f64, length: f64, width: f64, u: f64, w: f64) -> f64 {
    let f = body_drag(rho, chi_e, length, width, u, w);
    -(f[0] * u + f[2] * w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn induced_speed_limits() {
        // hover: V_ind = k v0
        assert_relative_eq!(induced_speed(1.5, 1.2, 0.0), 1.8, epsilon = 1e-12);
        // fast flight: V_ind -> (k v0)^2 / vb
        let v = induced_speed(1.0, 1.0, 100.0);
        assert_relative_eq!(v, 1.0 / 100.0, epsilon = 1e-6);
        assert!(induced_speed_hover(1.0, 1.2, 0.0, 0.05, 0.3).is_none());
        assert!(
            induced_speed_hover(1.0, 1.2, 2.0, 0.05, std::f64::consts::FRAC_PI_2 + 0.1).is_none()
        );
    }

    #[test]
    fn cos_of_body_angle_without_cos() {
        for (chi, u, w) in [(0.3, 2.0, 0.1), (1.2, 0.5, 1.5), (1.0, -1.0, 0.2), (-0.4, 0.1, -2.0)] {
            let ce = body_angle_of_attack(chi, u, w);
            assert_relative_eq!(
                cos_body_angle_of_attack(f64::sin(chi), f64::cos(chi), u, w),
                ce.cos(),
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn body_angle_reflection() {
        assert_relative_eq!(body_angle_of_attack(0.3, 2.0, 0.0), 0.3);
        // climbing steeply backwards: reflected into (-pi/2, pi/2]
        let ce = body_angle_of_attack(1.0, -1.0, 0.0);
        assert!(ce.abs() <= std::f64::consts::FRAC_PI_2);
        assert_relative_eq!(ce, std::f64::consts::PI - (1.0 + std::f64::consts::PI));
    }
}
