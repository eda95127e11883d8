//! Frames and rotations (docs/model.md section 1). One source of truth for the conventions.
//!
//! - body-attached `b`: x forward (horizontal), z down (gravity), y = z x x (right wing);
//! - body-long `l`: `v_b = Ry(chi) v_l`, chi > 0 nose up;
//! - stroke plane `s`: `v_b = Rx(beta_r) Ry(-beta) v_s`;
//! - wing `w`: `v_s = Rz(phi) Rx(theta) v_w`, y_w the span (pitching) axis.
//!
//! The left wing is the mirror image of the right in the sagittal plane: with
//! `P = diag(1, -1, 1)`, `F_left = P F_right`, `M_left = -P M_right`.

use nalgebra::{Matrix3, Vector3};

pub type V3 = Vector3<f64>;
pub type M3 = Matrix3<f64>;

/// Active rotation about x from the angle's sine and cosine.
#[inline]
pub fn rx_sc((s, c): (f64, f64)) -> M3 {
    M3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Active rotation about y from the angle's sine and cosine.
#[inline]
pub fn ry_sc((s, c): (f64, f64)) -> M3 {
    M3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Active rotation about z from the angle's sine and cosine.
#[inline]
pub fn rz_sc((s, c): (f64, f64)) -> M3 {
    M3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Active rotation by `a` (rad) about x.
pub fn rx(a: f64) -> M3 {
    rx_sc(a.sin_cos())
}

/// Active rotation by `a` (rad) about y.
pub fn ry(a: f64) -> M3 {
    ry_sc(a.sin_cos())
}

/// Active rotation by `a` (rad) about z.
pub fn rz(a: f64) -> M3 {
    rz_sc(a.sin_cos())
}

/// Stroke plane to body: `R_s^b = Rx(beta_r) Ry(-beta)`.
pub fn r_sb(beta_r: f64, beta: f64) -> M3 {
    rx(beta_r) * ry(-beta)
}

/// Wing to body, right wing: `R_w^b = Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta)` (SI [22]).
pub fn r_wb(beta_r: f64, beta: f64, phi: f64, theta: f64) -> M3 {
    r_sb(beta_r, beta) * rz(phi) * rx(theta)
}

/// Body-long to body-attached: `Ry(chi)`.
pub fn r_lb(chi: f64) -> M3 {
    ry(chi)
}

/// Wing-tip (span axis) direction in the stroke-plane frame.
pub fn tip_direction_s(phi: f64, theta: f64) -> V3 {
    V3::new(-phi.sin() * theta.cos(), phi.cos() * theta.cos(), theta.sin())
}

/// A force (polar vector) of the right wing reflected onto the left wing: `P F`.
pub fn mirror_force(f: &V3) -> V3 {
    V3::new(f.x, -f.y, f.z)
}

/// A moment (pseudovector) of the right wing reflected onto the left wing: `-P M`.
pub fn mirror_moment(m: &V3) -> V3 {
    V3::new(-m.x, m.y, -m.z)
}

/// Both wings' force from the right wing's: `F + P F = (2 Fx, 0, 2 Fz)`.
pub fn both_wings_force(f: &V3) -> V3 {
    f + mirror_force(f)
}

/// Both wings' moment from the right wing's: `M - P M = (0, 2 My, 0)`.
pub fn both_wings_moment(m: &V3) -> V3 {
    m + mirror_moment(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn ang() -> impl Strategy<Value = f64> {
        -7.0f64..7.0
    }

    proptest! {
        #[test]
        fn rotations_are_proper_orthonormal(a in ang()) {
            for r in [rx(a), ry(a), rz(a)] {
                assert_relative_eq!(r.transpose() * r, M3::identity(), epsilon = 1e-12);
                assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-12);
            }
        }

        #[test]
        fn rotations_compose_and_invert(a in ang(), b in ang()) {
            for f in [rx as fn(f64) -> M3, ry, rz] {
                assert_relative_eq!(f(a) * f(b), f(a + b), epsilon = 1e-12);
                assert_relative_eq!(f(a).transpose(), f(-a), epsilon = 1e-12);
            }
        }

        #[test]
        fn wing_frame_maps_span_axis_to_tip_direction(br in ang(), b in ang(), p in ang(), t in ang()) {
            let y = V3::new(0.0, 1.0, 0.0);
            let expect = r_sb(br, b) * tip_direction_s(p, t);
            assert_relative_eq!(r_wb(br, b, p, t) * y, expect, epsilon = 1e-12);
            // round trip body -> wing -> body
            let v = V3::new(0.3, -1.2, 2.5);
            let r = r_wb(br, b, p, t);
            assert_relative_eq!(r * (r.transpose() * v), v, epsilon = 1e-12);
        }

        #[test]
        fn mirror_rule_is_the_sagittal_reflection(fx in -5.0f64..5.0, fy in -5.0f64..5.0, fz in -5.0f64..5.0,
                                                   px in -1.0f64..1.0, py in -1.0f64..1.0, pz in -1.0f64..1.0) {
            // A force f at point p on the right; its mirror image is P f at P p. The moment of
            // the mirror image, (P p) x (P f), equals -P (p x f) for the reflection P.
            let p_ = M3::from_diagonal(&V3::new(1.0, -1.0, 1.0));
            let f = V3::new(fx, fy, fz);
            let p = V3::new(px, py, pz);
            let m_left = (p_ * p).cross(&(p_ * f));
            assert_relative_eq!(m_left, mirror_moment(&p.cross(&f)), epsilon = 1e-12);
            assert_relative_eq!(p_ * f, mirror_force(&f), epsilon = 1e-15);
            let both = both_wings_force(&f);
            assert_relative_eq!(both, V3::new(2.0 * fx, 0.0, 2.0 * fz), epsilon = 1e-12);
        }
    }

    #[test]
    fn downstroke_runs_forward_and_down() {
        // x_s in b is (cos beta, 0, sin beta) with z down.
        let beta: f64 = 0.4;
        let xs = r_sb(0.0, beta) * V3::new(1.0, 0.0, 0.0);
        assert_relative_eq!(xs, V3::new(beta.cos(), 0.0, beta.sin()), epsilon = 1e-15);
        // chi > 0 raises the head: x_l in b points up (negative z).
        let xl = r_lb(0.3) * V3::new(1.0, 0.0, 0.0);
        assert!(xl.z < 0.0 && xl.x > 0.0);
    }
}
