//! Aerodynamic power (docs/model.md section 7): induced (Rankine-Froude with the SI's forward-flight
//! correction [38]-[39]), profile ([32]-[36]) and parasite ([41]-[47]).
//!
//! Each formula once, for any [`Real`] scalar: the kernel runs them on `f64`, the exact
//! derivatives ([`crate::tangent`]) on dual numbers.

use crate::real::Real;
use std::f64::consts::{FRAC_PI_2, PI};

/// The profile drag coefficient's constant, `C_D,pro = 7 / sqrt(Re)` [34].
pub const CD_PROFILE: f64 = 7.0;
/// The body drag coefficient `C_D,b = CD_BODY_2 chi_e^2 + CD_BODY_0` [43].
pub const CD_BODY_2: f64 = 0.977;
pub const CD_BODY_0: f64 = 0.1;
/// The body lift coefficient `C_L,b = CD_BODY_2 chi_e^2 + CL_BODY_1 chi_e` [44].
pub const CL_BODY_1: f64 = 1.364;

/// Profile drag coefficient `7 / sqrt(Re)` [34].
#[inline]
pub fn cd_profile<T: Real>(reynolds: T) -> T {
    reynolds.sqrt().recip() * CD_PROFILE
}

/// Hover induced speed `sqrt(m g / (2 rho phi_pp R^2 cos beta_bar))` [39], or `None` where it
/// is undefined (no sweep, or a stroke plane at or beyond vertical).
#[inline]
pub fn induced_speed_hover<T: Real>(
    weight: f64, rho: f64, phi_pp: T, length: f64, beta_mean: T,
) -> Option<T> {
    let cb = beta_mean.cos();
    if !(phi_pp.re() > 0.0) || !(cb.re() > 0.0) {
        return None;
    }
    Some(((phi_pp * cb * (2.0 * rho * length * length)).recip() * weight).sqrt())
}

/// Induced speed in forward flight at body speed `vb` [38]:
/// `sqrt(-vb^2/2 + sqrt((k v0)^4 + vb^4/4))` (0 where the radicand is not positive).
#[inline]
pub fn induced_speed<T: Real>(v0: T, k: f64, vb: T) -> T {
    let kv = v0 * k;
    let vb2 = vb * vb;
    let x = vb2 * -0.5 + (kv.powi(4) + vb2 * vb2 * 0.25).sqrt();
    if x.re() > 0.0 {
        x.sqrt()
    } else {
        T::from(0.0)
    }
}

/// The wingstroke's profile and induced power from the means of its samples: `v_mean_r2` the
/// mean `|V|` at `r2`, `pro` and `fz` the means of the profile power and of the profile drag's
/// z_b force per unit `C_D,pro`, `p_par` the parasite power, `v_ind` the induced speed,
/// `weight` the moth's (N), `re_per_speed` `rho c_mean / mu` (s/m). `None` where the Reynolds
/// number is not positive; else `[Re, C_D,pro, P_pro, F_up,pro, P_ind, P_total]` [32]-[40].
#[inline]
pub fn stroke_power<T: Real>(
    v_mean_r2: T, pro: T, fz: T, p_par: T, v_ind: T, weight: f64, re_per_speed: f64,
) -> Option<[T; 6]> {
    let reynolds = v_mean_r2 * re_per_speed;
    if !(reynolds.re() > 0.0) {
        return None;
    }
    let cd_pro = cd_profile(reynolds);
    let p_pro = cd_pro * pro;
    let f_up_pro = -(cd_pro * fz);
    let p_ind = v_ind * (-f_up_pro + weight);
    Some([reynolds, cd_pro, p_pro, f_up_pro, p_ind, p_ind + p_pro + p_par])
}

/// Body angle of attack `chi + atan2(w, u)` [45], reflected into (-pi/2, pi/2].
#[inline]
pub fn body_angle_of_attack<T: Real>(chi: T, u: T, w: T) -> T {
    reflect_body_angle(chi + w.atan2(u))
}

/// [`body_angle_of_attack`] from `chi + atan2(w, u)`: its reflection into (-pi/2, pi/2].
#[inline]
pub fn reflect_body_angle<T: Real>(ce: T) -> T {
    if ce.re() > FRAC_PI_2 {
        T::from(PI) - ce
    } else if ce.re() < -FRAC_PI_2 {
        T::from(-PI) - ce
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
#[inline]
pub fn cd_body<T: Real>(chi_e: T) -> T {
    chi_e * chi_e * CD_BODY_2 + CD_BODY_0
}

/// Body lift coefficient [44].
pub fn cl_body(chi_e: f64) -> f64 {
    CD_BODY_2 * chi_e * chi_e + CL_BODY_1 * chi_e
}

/// Body width from mass and length [47]: `sqrt(6 m_b / (pi l_b rho_b))`, m.
pub fn body_width(body_mass: f64, length: f64, rho_body: f64) -> f64 {
    (6.0 * body_mass / (PI * length * rho_body)).sqrt()
}

/// Body drag force `-1/2 rho C_D,b S_b |V_b| V_b` (N, body frame), `V_b = (u, 0, w)` the body's
/// velocity relative to the air, `S_b = pi/4 l_b w_b cos chi_e` [42], [46]. It acts at the COM.
#[inline]
pub fn body_drag<T: Real>(rho: f64, chi_e: T, length: f64, width: f64, u: T, w: T) -> [T; 3] {
    body_drag_with_cos(rho, chi_e, chi_e.cos(), length, width, u, w)
}

/// [`body_drag`] given `cos(chi_e)` as well (the kernel has it without a `cos` call:
/// see [`cos_body_angle_of_attack`]).
#[inline]
pub fn body_drag_with_cos<T: Real>(
    rho: f64, chi_e: T, cos_chi_e: T, length: f64, width: f64, u: T, w: T,
) -> [T; 3] {
    let sb = cos_chi_e * (PI / 4.0 * length * width);
    let q = cd_body(chi_e) * sb * (u * u + w * w).sqrt() * (0.5 * rho);
    [-(q * u), T::from(0.0), -(q * w)]
}

/// Parasite power `F_D,b . V_b = 1/2 rho C_D,b S_b |V_b|^3` [41] (W), from the body drag `f`
/// ([`body_drag`]) and the velocity `(u, w)` it was computed for.
#[inline]
pub fn parasite_power_of<T: Real>(f: &[T; 3], u: T, w: T) -> T {
    -(f[0] * u + f[2] * w)
}

/// [`parasite_power_of`] the [`body_drag`] at `chi_e`, `(u, w)`.
pub fn parasite_power(rho: f64, chi_e: f64, length: f64, width: f64, u: f64, w: f64) -> f64 {
    parasite_power_of(&body_drag(rho, chi_e, length, width, u, w), u, w)
}
#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The formulas as the kernel had them on `f64` before they were written once for both
    /// scalar types (frozen copies): the generic ones on `f64` agree to rounding.
    #[test]
    fn generic_formulas_on_f64_are_the_f64_ones_they_replace() {
        let old_cd_profile = |re: f64| 7.0 / re.sqrt();
        let old_hover = |wt: f64, rho: f64, pp: f64, l: f64, bm: f64| {
            (wt / (2.0 * rho * pp * l * l * bm.cos())).sqrt()
        };
        let old_induced = |v0: f64, k: f64, vb: f64| {
            let (kv, vb2) = (k * v0, vb * vb);
            (-vb2 / 2.0 + (kv.powi(4) + vb2 * vb2 / 4.0).sqrt()).max(0.0).sqrt()
        };
        let old_drag = |rho: f64, ce: f64, l: f64, wd: f64, u: f64, w: f64| {
            let sb = std::f64::consts::PI / 4.0 * l * wd * ce.cos();
            let q = 0.5 * rho * (0.977 * ce * ce + 0.1) * sb * (u * u + w * w).sqrt();
            [-q * u, 0.0, -q * w]
        };
        let close = |a: f64, b: f64| (a - b).abs() <= 4e-16 * b.abs().max(1e-300);
        for i in 0..50 {
            let x = i as f64 / 49.0;
            let (u, w, chi) = (3.0 * x - 0.5, 1.0 - 2.5 * x, 1.4 * x - 0.3);
            assert!(close(cd_profile(50.0 + 3000.0 * x), old_cd_profile(50.0 + 3000.0 * x)));
            let h = induced_speed_hover(0.015, 1.2, 1.0 + 1.5 * x, 0.05, 0.1 + x).unwrap();
            assert!(close(h, old_hover(0.015, 1.2, 1.0 + 1.5 * x, 0.05, 0.1 + x)));
            assert!(close(induced_speed(h, 1.2, 5.0 * x), old_induced(h, 1.2, 5.0 * x)));
            let ce = body_angle_of_attack(chi, u, w);
            let (new, old) =
                (body_drag(1.2, ce, 0.045, 0.008, u, w), old_drag(1.2, ce, 0.045, 0.008, u, w));
            for k in [0, 2] {
                assert!((new[k] - old[k]).abs() <= 1e-15 * old[0].abs().max(old[2].abs()));
            }
            let p_old = -(old[0] * u + old[2] * w);
            assert!(
                (parasite_power(1.2, ce, 0.045, 0.008, u, w) - p_old).abs() <= 1e-15 * p_old.abs()
            );
        }
    }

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
