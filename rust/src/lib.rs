//! mothbem: the quasi-steady blade-element model of moth flight (Aiello, Sikandar et al. 2021,
//! supplementary text), as fixed by the project's docs/model.md.
//!
//! The numerical modules know nothing of Python:
//!
//! - [`frames`]: rotation matrices, the wing-to-body transform and the left-wing mirror rule;
//! - [`kinematics`]: sampled kinematic states, and their sampling from Fourier series;
//! - [`strips`]: the blade-element strip table (structure of arrays, padded for SIMD);
//! - [`aero`]: per-strip translational and rotational coefficients, added-mass sums;
//! - [`inertia`]: inertial force and power of the wing's mass;
//! - [`power`]: induced, profile and parasite power (generic over [`real::Real`]);
//! - [`wing`]: one wing at one sample, its geometry and its loads, once for every scalar type
//!   (small vector algebra in [`vec3`]);
//! - [`model`]: one evaluation over a wingstroke (time series or means only);
//! - [`batch`]: many evaluations for one moth, in parallel with rayon;
//! - [`aero_grad`]: the strip sums' exact derivatives (hand-derived);
//! - [`tangent`]: exact derivatives of the wingstroke means (forward mode, dual numbers);
//! - [`limits`]: the largest sizes accepted, checked before any allocation;
//! - [`simd`]: the vector instruction sets (one detection, one dispatch, each level's loops).
//!
//! [`bindings`] (feature `python`) is the only place that knows pyo3.

// Checks are written `!(x > 0.0)` on purpose: NaN must fail them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Numerical loops over parallel arrays index several of them at once: the index is the
// clearer form, and the one the vectoriser is known to handle.
#![allow(clippy::needless_range_loop)]
// The kernel's entry points take the model's quantities one by one, named as in docs/model.md.
#![allow(clippy::too_many_arguments)]

pub mod aero;
pub mod aero_grad;
pub mod batch;
pub mod error;
pub mod frames;
pub mod inertia;
pub mod kinematics;
pub mod limits;
pub mod model;
pub mod power;
pub mod real;
pub mod simd;
pub mod strips;
pub mod tangent;
pub mod vec3;
pub mod wing;

#[cfg(feature = "python")]
mod bindings;

pub use error::ModelError;
