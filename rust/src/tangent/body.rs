//! The body's motion relative to the air beyond the source's Fourier series (docs/model.md
//! section 12): the side-slip speed `v`, the roll, pitch and yaw rates `p`, `q`, `r` and the
//! roll attitude, constant over the wingstroke; and the left wing's airflow as the mirror of
//! the right's.
//!
//! The source's body frame `b` has x forward along the horizontal, y to the right wing and z
//! down, and turns with neither the body's pitch nor its roll; its kinematics give the
//! body's velocity `(u, 0, w)` and pitch rate `chi'` over the wingstroke. Here the body's
//! velocity is `V = (u, v, w)` and its angular velocity `Omega_b = (p, chi' + q, r)`, both in
//! `b`. A roll attitude turns the body and its wings about `b`'s x axis: the wings then see
//! `V' = Rx(roll)^T V` and `Omega_b' = Rx(roll)^T Omega_b` in the rolled frame, and their loads
//! turn back with `Rx(roll)`. An extra pitch rate turns the stroke plane with the body (it
//! adds to `chi'` and subtracts from `beta'`, so `beta + chi` moves as the kinematics say).
//!
//! With `v = p = r = roll = 0` the wings see mirror-image airflow and the right wing's loads
//! mirrored give both wings' (the fast path); otherwise the left wing is computed as a right
//! wing in the mirrored airflow `(u, -v, w)`, `(-p, q, -r)`, and its loads mirrored back.
use super::*;

/// The body's motion beyond the Fourier series, in `b` (SI: m/s, rad/s, rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Body {
    /// Side-slip speed relative to the air (m/s, towards the right wing > 0).
    pub v: f64,
    /// Roll rate (rad/s, right wing down > 0).
    pub p: f64,
    /// Pitch rate added to `chi'` (rad/s, nose up > 0).
    pub q: f64,
    /// Yaw rate (rad/s, nose to the right > 0).
    pub r: f64,
    /// Roll attitude (rad, right wing down > 0).
    pub roll: f64,
}

impl Body {
    /// The components' names, in the order of [`Body::to_array`].
    pub const NAMES: [&'static str; 5] = ["v", "p", "q", "r", "roll"];

    pub fn to_array(&self) -> [f64; 5] {
        [self.v, self.p, self.q, self.r, self.roll]
    }

    pub fn from_array(a: [f64; 5]) -> Self {
        Body { v: a[0], p: a[1], q: a[2], r: a[3], roll: a[4] }
    }

    /// Each component finite, its name in the error.
    pub fn check(&self) -> Result<(), ModelError> {
        for (name, x) in Self::NAMES.iter().zip(self.to_array()) {
            check_scalar(name, x, false)?;
        }
        Ok(())
    }

    /// Whether the left and right wings can see different airflow.
    pub fn lateral(&self) -> bool {
        self.v != 0.0 || self.p != 0.0 || self.r != 0.0 || self.roll != 0.0
    }
}

/// [`Body`] at `T`, with the sine and cosine of the roll.
#[derive(Debug, Clone, Copy)]
pub(super) struct BodyT<T> {
    pub(super) v: T,
    pub(super) p: T,
    pub(super) q: T,
    pub(super) r: T,
    pub(super) sc_roll: (T, T),
    /// The left wing needs its own airflow (a lateral value or direction).
    pub(super) lateral: bool,
    /// Any motion to add at all (else [`moved`] is the identity).
    pub(super) active: bool,
}

impl<T: Real> BodyT<T> {
    /// Seeded from the point's values and the directions' components.
    pub(super) fn seed(pt: &Body, dirs: &[Direction]) -> Self {
        let seed = |k: usize| {
            let eps: Vec<f64> = dirs.iter().map(|d| d.body.to_array()[k]).collect();
            (T::seed(pt.to_array()[k], &eps), eps.iter().any(|e| *e != 0.0))
        };
        let [(v, dv), (p, dp), (q, dq), (r, dr), (roll, droll)] = std::array::from_fn(seed);
        let lateral = pt.lateral() || dv || dp || dr || droll;
        BodyT { v, p, q, r, sc_roll: roll.sin_cos(), lateral, active: lateral || dq || pt.q != 0.0 }
    }
}

/// The sample `s` as the (right) wing sees it in the rolled frame, the body's motion added.
#[inline(always)]
pub(super) fn moved<T: Real>(b: &BodyT<T>, s: &State<T>) -> State<T> {
    if !b.active {
        return *s;
    }
    let (sr, cr) = b.sc_roll;
    let mut m = *s;
    // V' = Rx(roll)^T (u, v, w), Omega_b' = Rx(roll)^T (p, chi' + q, r).
    let oy = s.dchi + b.q;
    m.v = cr * b.v + sr * s.w;
    m.w = cr * s.w - sr * b.v;
    m.p = b.p;
    let qy = cr * oy + sr * b.r;
    m.r = cr * b.r - sr * oy;
    m.dr = -(sr * s.ddchi);
    // The stroke plane turns with the body: beta' loses what chi' gains.
    m.dchi = qy;
    m.dbeta = s.dbeta - (qy - s.dchi);
    m.ddbeta = s.ddbeta - (cr - 1.0) * s.ddchi;
    m
}

/// The airflow the left wing sees, as a right wing: the mirror image of `s`.
#[inline(always)]
pub(super) fn mirrored<T: Real>(s: &State<T>) -> State<T> {
    let mut m = *s;
    m.v = -s.v;
    m.p = -s.p;
    m.r = -s.r;
    m.dr = -s.dr;
    m
}

/// A force of the mirror-image wing, mirrored back across the body's x-z plane.
#[inline(always)]
pub(super) fn mirror_force<T: Real>(f: &V<T>) -> V<T> {
    V::new(f.x, -f.y, f.z)
}

/// A moment (an axial vector) of the mirror-image wing, mirrored back.
#[inline(always)]
pub(super) fn mirror_moment<T: Real>(m: &V<T>) -> V<T> {
    V::new(-m.x, m.y, -m.z)
}

/// `Rx(roll) x`: a vector of the rolled frame in `b`.
#[inline(always)]
pub(super) fn unroll<T: Real>((s, c): (T, T), x: &V<T>) -> V<T> {
    V::new(x.x, c * x.y - s * x.z, s * x.y + c * x.z)
}
