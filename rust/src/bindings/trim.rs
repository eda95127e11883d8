//! The trim's residual map and exact Jacobian held in Rust (issue 21 point 4): a
//! `mothbem._core.TrimProblem` keeps a search's model, start table, parameter layout and
//! directions, so that each residual and each Jacobian of a local solve is one call taking the
//! normalised free parameters. The arithmetic is `mothbem.equilibrium.problem.Problem`'s (its
//! Python path stays for the reported points), operation for operation, so both give the same
//! numbers: `tests/equilibrium/test_trim_kernel.py` checks them against each other.

use super::{err, guard, input_err, slice, PyModel};
use crate::batch::{self, Params};
use crate::kinematics::{Coeffs, N_COEFFS, N_VARS};
use crate::limits;
use crate::tangent;
use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// Entries of a trim parameter vector (`mothbem.equilibrium.bounds.PARAMETERS`).
const N_PARAMS: usize = 14;
/// The angle rows of the table (chi, beta, phi, theta, alpha), whose mean and p-p are set.
const N_ANGLES: usize = 5;
/// The kernel outputs the residuals read: F_x, F_z, M_y, the inertial force's x and z, the body
/// drag's x and z (`tangent::OUTPUTS`).
const FX: usize = 0;
const FZ: usize = 2;
const MY: usize = 4;
const INR: [usize; 2] = [6, 8];
const BODY: [usize; 2] = [9, 11];

/// A search's residual problem (see the module docs).
#[pyclass(frozen, module = "mothbem._core", name = "TrimProblem")]
pub(super) struct PyTrimProblem {
    model: Py<PyModel>,
    table0: Coeffs,
    pp0: [f64; N_ANGLES],
    mean_index: [usize; N_ANGLES],
    pp_index: [usize; N_ANGLES],
    /// Places of n, beta_r, k_L, k_D in a parameter vector.
    scalar_index: [usize; 4],
    start: [f64; N_PARAMS],
    free: Vec<usize>,
    lo: Vec<f64>,
    width: Vec<f64>,
    weight: f64,
    r2: f64,
    body_drag: bool,
    inertial: bool,
    n_samples: usize,
    jacobian_samples: usize,
    dirs: Vec<tangent::Direction>,
}

fn fixed<const N: usize>(name: &str, x: &[f64]) -> PyResult<[f64; N]> {
    x.try_into().map_err(|_| input_err(format!("{name} must have {N} entries, got {}", x.len())))
}

fn places<const N: usize>(name: &str, x: &[usize]) -> PyResult<[usize; N]> {
    if x.iter().any(|&i| i >= N_PARAMS) {
        return Err(input_err(format!("{name} must index a parameter vector of {N_PARAMS}")));
    }
    x.try_into().map_err(|_| input_err(format!("{name} must have {N} entries, got {}", x.len())))
}

#[pymethods]
impl PyTrimProblem {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: Py<PyModel>, table0: PyReadonlyArray2<f64>, pp0: PyReadonlyArray1<f64>,
        mean_index: Vec<usize>, pp_index: Vec<usize>, scalar_index: Vec<usize>,
        start: PyReadonlyArray1<f64>, free: Vec<usize>, lo: PyReadonlyArray1<f64>,
        hi: PyReadonlyArray1<f64>, weight: f64, r2: f64, body_drag: bool, inertial: bool,
        n_samples: usize, jacobian_samples: usize, dcoeffs: PyReadonlyArray3<f64>,
        dn: PyReadonlyArray1<f64>, dbeta_r: PyReadonlyArray1<f64>, dk_l: PyReadonlyArray1<f64>,
        dk_d: PyReadonlyArray1<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            limits::check_n_samples(n_samples).map_err(err)?;
            limits::check_n_samples(jacobian_samples).map_err(err)?;
            let k = free.len();
            if k == 0 || k > limits::MAX_DIRECTIONS || free.iter().any(|&i| i >= N_PARAMS) {
                return Err(input_err(format!("free must index 1 to {N_PARAMS} parameters")));
            }
            let (lo, hi) = (slice("lo", &lo)?, slice("hi", &hi)?);
            let shape = dcoeffs.shape().to_vec();
            if shape != [k, N_VARS, N_COEFFS] {
                return Err(input_err(format!(
                    "dcoeffs must have shape ({k}, 7, 7), got {shape:?}"
                )));
            }
            let a = dcoeffs.as_slice().map_err(|_| input_err("dcoeffs must be contiguous"))?;
            let d = [slice("dn", &dn)?, slice("dbeta_r", &dbeta_r)?, slice("dk_L", &dk_l)?];
            let dd = slice("dk_D", &dk_d)?;
            if lo.len() != k || hi.len() != k || d.iter().any(|x| x.len() != k) || dd.len() != k {
                return Err(input_err(format!("lo, hi and the directions need {k} entries")));
            }
            let t = table0.as_slice().map_err(|_| input_err("table0 must be contiguous"))?;
            if t.len() != N_VARS * N_COEFFS {
                return Err(input_err("table0 must have shape (7, 7)"));
            }
            let dirs = (0..k)
                .map(|j| tangent::Direction {
                    coeffs: super::coeffs_from(
                        &a[j * N_VARS * N_COEFFS..(j + 1) * N_VARS * N_COEFFS],
                    ),
                    n: d[0][j],
                    beta_r: d[1][j],
                    k_l: d[2][j],
                    k_d: dd[j],
                    body: tangent::Body::default(),
                })
                .collect();
            let finite = lo.iter().chain(hi).all(|x| x.is_finite());
            if !(finite && weight.is_finite() && r2.is_finite() && weight > 0.0 && r2 > 0.0) {
                return Err(input_err("weight, r2 and the bounds must be finite (weight, r2 > 0)"));
            }
            Ok(Self {
                model,
                table0: super::coeffs_from(t),
                pp0: fixed("pp0", slice("pp0", &pp0)?)?,
                mean_index: places("mean_index", &mean_index)?,
                pp_index: places("pp_index", &pp_index)?,
                scalar_index: places("scalar_index", &scalar_index)?,
                start: fixed("start", slice("start", &start)?)?,
                free,
                lo: lo.to_vec(),
                width: lo.iter().zip(hi).map(|(l, h)| h - l).collect(),
                weight,
                r2,
                body_drag,
                inertial,
                n_samples,
                jacobian_samples,
                dirs,
            })
        })
    }

    /// `(B, 3)` residuals at `(B, k)` normalised points, possibly non-finite: one kernel call
    /// (the Python path's `Problem.evaluate(space.full(x))`). `parallel`: one point has its
    /// samples split over the kernel's thread pool (the same bits).
    #[pyo3(signature = (x, parallel = false))]
    fn residuals<'py>(
        &self, py: Python<'py>, x: PyReadonlyArray2<f64>, parallel: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let k = self.free.len();
            if x.shape()[1] != k {
                return Err(input_err(format!("x must have shape (B, {k}), got {:?}", x.shape())));
            }
            let xs = x.as_slice().map_err(|_| input_err("x must be contiguous"))?;
            let b = x.shape()[0];
            limits::check_batch(b).map_err(err)?;
            let params: Vec<Params> = xs.chunks_exact(k).map(|row| self.params(row)).collect();
            let m = self.model.get();
            let out = py
                .detach(|| {
                    batch::evaluate_batch_with(
                        &m.moth,
                        &params,
                        self.n_samples,
                        &m.consts,
                        &m.opts,
                        false,
                        parallel,
                    )
                })
                .map_err(err)?;
            let (w, wr2) = (self.weight, self.weight * self.r2);
            let mut res = Vec::with_capacity(3 * b);
            for s in &out {
                let (f, mo) = (s.force(), s.moment());
                let mut e = [0.0_f64; 3];
                if self.body_drag {
                    e = [e[0] + s.f_body[0], 0.0, e[2] + s.f_body[2]];
                }
                if self.inertial {
                    e = [e[0] + s.f_inr[0], 0.0, e[2] + s.f_inr[2]];
                }
                let (mut r0, mut r1) = (f[0] / w, f[2] / w + 1.0);
                if self.body_drag || self.inertial {
                    r0 += e[0] / w;
                    r1 += e[2] / w;
                }
                res.extend_from_slice(&[r0, r1, mo[1] / wr2]);
            }
            Ok(res.into_pyarray(py).reshape([b, 3])?.into_any())
        })
    }

    /// `(3, k)` exact Jacobian of the residuals at normalised point `x` (`k`,), at the
    /// Jacobian's samples, and whether the kernel's rows it reads were finite (the Python
    /// path's `Problem.jacobian`). `parallel`: the samples' chunks on the kernel's thread pool
    /// (a search of one worker), or all on the calling thread (the same bits either way).
    #[pyo3(signature = (x, parallel = false))]
    fn jacobian<'py>(
        &self, py: Python<'py>, x: PyReadonlyArray1<f64>, parallel: bool,
    ) -> PyResult<(Bound<'py, PyAny>, bool)> {
        guard(|| {
            let k = self.free.len();
            let xs = slice("x", &x)?;
            if xs.len() != k {
                return Err(input_err(format!("x must have {k} entries, got {}", xs.len())));
            }
            let p = self.params(xs);
            let pt = tangent::Point {
                coeffs: p.coeffs,
                n: p.n,
                beta_r: p.beta_r,
                k_l: p.k_l,
                k_d: p.k_d,
                body: tangent::Body::default(),
            };
            let m = self.model.get();
            let jac = py
                .detach(|| {
                    tangent::jacobian(
                        &m.moth,
                        &pt,
                        &self.dirs,
                        self.jacobian_samples,
                        &m.consts,
                        &m.opts,
                        false,
                        parallel,
                    )
                })
                .map_err(err)?;
            let ok = jac.d.iter().all(|d| d[..12].iter().all(|v| v.is_finite()));
            let (w, wr2) = (self.weight, self.weight * self.r2);
            let mut out = vec![0.0; 3 * k];
            for (j, d) in jac.d.iter().enumerate() {
                let mut r = [d[FX] / w, d[FZ] / w, d[MY] / wr2];
                if self.body_drag {
                    r[0] += d[BODY[0]] / w;
                    r[1] += d[BODY[1]] / w;
                }
                if self.inertial {
                    r[0] += d[INR[0]] / w;
                    r[1] += d[INR[1]] / w;
                }
                for (q, v) in r.iter().enumerate() {
                    out[q * k + j] = v * self.width[j];
                }
            }
            Ok((out.into_pyarray(py).reshape([3, k])?.into_any(), ok))
        })
    }

    /// Free parameters.
    #[getter]
    fn size(&self) -> usize {
        self.free.len()
    }
}

impl PyTrimProblem {
    /// The kernel's input at normalised free parameters `x`: the parameter vector (`start`
    /// with `lo + x width` at the free places) and its table (each angle row's harmonics times
    /// its p-p ratio to the start's, or zero for a constant row; its mean set), as
    /// `ParameterSpace.full` and `Problem.tables` make them.
    fn params(&self, x: &[f64]) -> Params {
        let mut p = self.start;
        for (j, &i) in self.free.iter().enumerate() {
            p[i] = self.lo[j] + x[j] * self.width[j];
        }
        let mut c = self.table0;
        for v in 0..N_ANGLES {
            let scale = if self.pp0[v] == 0.0 { 0.0 } else { p[self.pp_index[v]] / self.pp0[v] };
            for h in 1..N_COEFFS {
                c[v][h] = self.table0[v][h] * scale;
            }
            c[v][0] = p[self.mean_index[v]];
        }
        let [n, beta_r, k_l, k_d] = self.scalar_index.map(|i| p[i]);
        Params { coeffs: c, n, beta_r, k_l, k_d }
    }
}
