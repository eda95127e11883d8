//! Small 3-vector algebra for `T: Real`, written out component by component.
//!
//! On `f64` these are nalgebra's own operations after inlining; on dual numbers nalgebra's
//! generic products cost several times these (they were a third of the forward mode's time),
//! so the model's formulas ([`crate::wing`], [`crate::tangent`]) use these.

use crate::real::Real;
use nalgebra::Vector3;

pub type V<T> = Vector3<T>;

/// `T`'s zero.
#[inline(always)]
pub fn zero<T: Real>() -> T {
    T::from(0.0)
}

/// `x` at `T`.
#[inline(always)]
pub fn k<T: Real>(x: f64) -> T {
    T::from(x)
}

#[inline(always)]
pub fn dot<T: Real>(a: &V<T>, b: &V<T>) -> T {
    a.x * b.x + a.y * b.y + a.z * b.z
}

#[inline(always)]
pub fn norm<T: Real>(v: &V<T>) -> T {
    dot(v, v).sqrt()
}

#[inline(always)]
pub fn cross<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    V::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// `y x v` for the unit span axis `y`: `(v.z, 0, -v.x)`.
#[inline(always)]
pub fn y_cross<T: Real>(v: &V<T>) -> V<T> {
    V::new(v.z, zero(), -v.x)
}

#[inline(always)]
pub fn scale<T: Real>(v: &V<T>, s: T) -> V<T> {
    V::new(v.x * s, v.y * s, v.z * s)
}

/// `v s` for a constant `s`.
#[inline(always)]
pub fn scale_f<T: Real>(v: &V<T>, s: f64) -> V<T> {
    V::new(v.x * s, v.y * s, v.z * s)
}

/// `a + b`.
#[inline(always)]
pub fn add<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    V::new(a.x + b.x, a.y + b.y, a.z + b.z)
}

/// `a - b`.
#[inline(always)]
pub fn sub<T: Real>(a: &V<T>, b: &V<T>) -> V<T> {
    V::new(a.x - b.x, a.y - b.y, a.z - b.z)
}

/// `-a`.
#[inline(always)]
pub fn neg<T: Real>(a: &V<T>) -> V<T> {
    V::new(-a.x, -a.y, -a.z)
}
