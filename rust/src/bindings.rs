//! The Python bindings: every pyo3 type of the crate lives here. Converts numpy arrays in,
//! every error to a `mothbem.exceptions` class in one place ([`err`]: `ModelError` to
//! `InputError` or `ModelOverflowError`, a panic to `InternalError`; every entry runs under
//! [`guard`]),
//! results to dicts of numpy arrays; releases the GIL around the numerical work.
//!
//! The arguments every evaluation shares (strips, body, constants, model switches) cross the
//! boundary once, as a [`PyModel`] built by keyword (`mothbem._core.Model`): their layout is
//! defined here and in `mothbem.model.evaluation._kernel_model`, and nowhere else.

use crate::aero::{AddedMassPitch, Aero, Polar, N_BASIS};
use crate::batch::{self, Params, StatesItem};
use crate::error::{catch_panic, ModelError};
use crate::kinematics::{self, Coeffs, States, N_COEFFS, N_VARS};
use crate::limits;
use crate::model::{
    self, BodyParams, Constants, Moth, Options, PitchRate, Series, Spanwise, Summary,
};
use crate::strips::StripTable;
use crate::tangent;
use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod trim;

pyo3::import_exception!(mothbem.exceptions, InputError);
pyo3::import_exception!(mothbem.exceptions, ModelOverflowError);
pyo3::import_exception!(mothbem.exceptions, InternalError);

/// What the kernel says when its arithmetic overflowed (`rust/src/model.rs`, `tangent.rs`:
/// "the model produced a non-finite <series> ...").
const OVERFLOW: &str = "the model produced a non-finite";

/// The one mapping of the kernel's errors to Python's: a non-finite result of the model (finite
/// inputs too large for f64; the message names the series) to
/// `mothbem.exceptions.ModelOverflowError`, any other `ModelError` (invalid input, named by
/// parameter) to `mothbem.exceptions.InputError`. Both are `ValueError`s.
fn err(e: ModelError) -> PyErr {
    if e.0.contains(OVERFLOW) {
        ModelOverflowError::new_err(e.0)
    } else {
        InputError::new_err(e.0)
    }
}

/// An invalid argument found by the bindings themselves, mapped by [`err`].
fn input_err(msg: impl Into<String>) -> PyErr {
    err(ModelError(msg.into()))
}

/// Run a binding's body; a panic becomes `mothbem.exceptions.InternalError` (a
/// `RuntimeError`) with its message instead of reaching the interpreter as pyo3's
/// `PanicException`.
fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_panic(f).unwrap_or_else(|msg| Err(InternalError::new_err(msg)))
}

fn slice<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    a.as_slice().map_err(|_| input_err(format!("{name} must be a contiguous float64 array")))
}

fn options(added_mass: &str, pitch_rate: &str, spanwise: &str) -> PyResult<Options> {
    let added_mass = match added_mass {
        "potential_flow" => AddedMassPitch::PotentialFlow,
        "as_printed" => AddedMassPitch::AsPrinted,
        x => {
            return Err(input_err(format!(
                "added_mass must be 'potential_flow' or 'as_printed', got {x:?}"
            )))
        }
    };
    let pitch_rate = match pitch_rate {
        "planar" => PitchRate::Planar,
        "exact" => PitchRate::Exact,
        x => return Err(input_err(format!("pitch_rate must be 'planar' or 'exact', got {x:?}"))),
    };
    let spanwise = match spanwise {
        "kept" => Spanwise::Kept,
        "removed" => Spanwise::Removed,
        x => {
            return Err(input_err(format!("spanwise_flow must be 'kept' or 'removed', got {x:?}")))
        }
    };
    Ok(Options { added_mass, pitch_rate, spanwise, aero: Aero::default() })
}

/// A validated blade-element strip table (`mothbem._core.StripTable`): what `mothbem.Wing`
/// hands the kernel, and where it reads its radius of the second moment of area.
#[pyclass(frozen, module = "mothbem._core", name = "StripTable")]
struct PyStripTable {
    inner: StripTable,
}

#[pymethods]
impl PyStripTable {
    #[new]
    fn new(
        r: PyReadonlyArray1<f64>, c: PyReadonlyArray1<f64>, e: PyReadonlyArray1<f64>,
        dr: PyReadonlyArray1<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            let inner = StripTable::new(
                slice("r", &r)?,
                slice("c", &c)?,
                slice("e", &e)?,
                slice("dr", &dr)?,
            )
            .map_err(err)?;
            Ok(PyStripTable { inner })
        })
    }

    /// Number of strips.
    #[getter]
    fn n_strips(&self) -> usize {
        self.inner.n_strips
    }

    /// Wing area `sum c dr`, m^2.
    #[getter]
    fn area(&self) -> f64 {
        self.inner.area
    }

    /// Wing length `r[-1] + dr[-1] / 2`, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }

    /// Radius of the second moment of area `sqrt(sum c r^2 dr / S)`, m.
    #[getter]
    fn r2(&self) -> f64 {
        self.inner.r2
    }
}

/// Everything an evaluation needs but the kinematics and trim factors (`mothbem._core.Model`):
/// the strips, the body, the constants and the model switches, validated once.
#[pyclass(frozen, module = "mothbem._core", name = "Model")]
struct PyModel {
    moth: Moth,
    consts: Constants,
    opts: Options,
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (strips, *, mass, wing_mass, length, hinge_x, hinge_z, rho, mu, g, rho_body, k_induced, added_mass, pitch_rate, spanwise_flow,
                        lift=None, lift_w=2.0, drag=None, drag_w=2.0, rotational=1.0, added_mass_translational=1.0, added_mass_pitch=1.0,
                        rotational_drag=0.0, wagner=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        strips: &Bound<'_, PyStripTable>, mass: f64, wing_mass: f64, length: f64, hinge_x: f64,
        hinge_z: f64, rho: f64, mu: f64, g: f64, rho_body: f64, k_induced: f64, added_mass: &str,
        pitch_rate: &str, spanwise_flow: &str, lift: Option<Vec<f64>>, lift_w: f64,
        drag: Option<Vec<f64>>, drag_w: f64, rotational: f64, added_mass_translational: f64,
        added_mass_pitch: f64, rotational_drag: f64, wagner: Option<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            let moth = Moth::new(
                strips.get().inner.clone(),
                BodyParams { mass, wing_mass, length, hinge_x, hinge_z },
            )
            .map_err(err)?;
            let consts = Constants { rho, mu, g, rho_body, k_induced };
            consts.check().map_err(err)?;
            let polar =
                |name: &str, c: Option<Vec<f64>>, w: f64, default: Polar| -> PyResult<Polar> {
                    match c {
                        None => Ok(Polar { w, ..default }),
                        Some(v) => {
                            let coef: [f64; N_BASIS] = v.as_slice().try_into().map_err(|_| {
                                input_err(format!(
                                    "{name} must have {N_BASIS} coefficients, got {}",
                                    v.len()
                                ))
                            })?;
                            Ok(Polar { coef, w })
                        }
                    }
                };
            let aero = Aero {
                lift: polar("lift", lift, lift_w, Polar::MANDUCA_LIFT)?,
                drag: polar("drag", drag, drag_w, Polar::MANDUCA_DRAG)?,
                rotational,
                am_translational: added_mass_translational,
                am_pitch: added_mass_pitch,
                rotational_drag,
                wagner,
            };
            aero.check().map_err(err)?;
            let mut opts = options(added_mass, pitch_rate, spanwise_flow)?;
            opts.aero = aero;
            Ok(PyModel { moth, consts, opts })
        })
    }

    /// Whether the polars are exactly the SI's, so the vectorised polynomial loops run.
    #[getter]
    fn fast_polars(&self) -> bool {
        self.opts.aero.polars_are_manduca()
    }

    /// Number of strips of the wing.
    #[getter]
    fn n_strips(&self) -> usize {
        self.moth.strips.n_strips
    }
}

fn coeffs_from(a: &[f64]) -> Coeffs {
    let mut c = [[0.0; N_COEFFS]; N_VARS];
    for v in 0..N_VARS {
        c[v].copy_from_slice(&a[v * N_COEFFS..(v + 1) * N_COEFFS]);
    }
    c
}

fn summary_dict<'py>(py: Python<'py>, m: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let v = |x: &nalgebra::Vector3<f64>| x.as_slice().to_vec().into_pyarray(py);
    d.set_item("force_translational", v(&m.f_tra))?;
    d.set_item("force_rotational", v(&m.f_rot))?;
    d.set_item("force_added_mass", v(&m.f_adm))?;
    d.set_item("moment_translational", v(&m.m_tra))?;
    d.set_item("moment_rotational", v(&m.m_rot))?;
    d.set_item("moment_added_mass", v(&m.m_adm))?;
    d.set_item("inertial_force", v(&m.f_inr))?;
    d.set_item("body_drag", v(&m.f_body))?;
    // the totals (translational + rotational) + added mass, as Python summed them before
    d.set_item("force_mean", v(&m.force()))?;
    d.set_item("moment_mean", v(&m.moment()))?;
    for (k, x) in [
        ("inertial_power", m.p_inr),
        ("mean_abs_inertial_power", m.p_inr_abs),
        ("parasite", m.p_par),
        ("profile", m.p_pro),
        ("induced", m.p_ind),
        ("total", m.p_tot),
        ("induced_speed_hover", m.v_ind0),
        ("induced_speed", m.v_ind),
        ("reynolds", m.reynolds),
        ("cd_profile", m.cd_pro),
        ("profile_lift", m.f_up_pro),
        ("mean_speed_r2", m.v_mean_r2),
        ("phi_pp", m.phi_pp),
        ("beta_mean", m.beta_mean),
        ("body_speed", m.body_speed),
    ] {
        d.set_item(k, x)?;
    }
    d.set_item("induced_defined", m.induced_defined)?;
    Ok(d)
}

fn series_dict<'py>(py: Python<'py>, s: Series, m: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = summary_dict(py, m)?;
    let n = s.n;
    let ser = PyDict::new(py);
    // the totals of the three components, each sample's (translational + rotational) + added
    // mass: the arithmetic of the means' totals ([`Summary::force`])
    let total = |a: &[f64], b: &[f64], c: &[f64]| -> Vec<f64> {
        a.iter().zip(b).zip(c).map(|((x, y), z)| x + y + z).collect()
    };
    ser.set_item("force", total(&s.f_tra, &s.f_rot, &s.f_adm).into_pyarray(py).reshape([n, 3])?)?;
    ser.set_item("moment", total(&s.m_tra, &s.m_rot, &s.m_adm).into_pyarray(py).reshape([n, 3])?)?;
    for (k, x) in [
        ("force_translational", s.f_tra),
        ("force_rotational", s.f_rot),
        ("force_added_mass", s.f_adm),
        ("moment_translational", s.m_tra),
        ("moment_rotational", s.m_rot),
        ("moment_added_mass", s.m_adm),
        ("inertial_force", s.f_inr),
        ("body_drag", s.f_body),
    ] {
        ser.set_item(k, x.into_pyarray(py).reshape([n, 3])?)?;
    }
    for (k, x) in [
        ("inertial_power", s.p_inr),
        ("profile_power", s.p_pro),
        ("parasite_power", s.p_par),
        ("chi_e", s.chi_e),
        ("speed_r2", s.v_r2),
        ("alpha_e_r2", s.alpha_e_r2),
    ] {
        ser.set_item(k, x.into_pyarray(py))?;
    }
    d.set_item("series", ser)?;
    Ok(d)
}

/// The `(7, 7)` coefficient table as `Coeffs`.
fn coeffs_arg(coeffs: &PyReadonlyArray2<f64>) -> PyResult<Coeffs> {
    let a = coeffs.as_slice().map_err(|_| input_err("coeffs must be a contiguous (7, 7) array"))?;
    if a.len() != N_VARS * N_COEFFS || coeffs.shape()[0] != N_VARS {
        return Err(input_err(format!("coeffs must have shape (7, 7), got {:?}", coeffs.shape())));
    }
    Ok(coeffs_from(a))
}

/// Sample Fourier kinematics: (7, 7) coefficients -> (7, 3, N) states.
#[pyfunction]
fn sample_fourier<'py>(
    py: Python<'py>, coeffs: PyReadonlyArray2<f64>, n: f64, beta_r: f64, n_samples: usize,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let c = coeffs_arg(&coeffs)?;
        let s = kinematics::try_sample_fourier(&c, n, beta_r, n_samples).map_err(err)?;
        Ok(s.data.into_pyarray(py).reshape([N_VARS, 3, n_samples])?.into_any())
    })
}

/// One evaluation from Fourier coefficients; time series and means.
#[pyfunction]
#[pyo3(signature = (model, coeffs, n, beta_r, k_l, k_d, n_samples, with_power=true))]
#[allow(clippy::too_many_arguments)]
fn evaluate_fourier<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, coeffs: PyReadonlyArray2<f64>, n: f64,
    beta_r: f64, k_l: f64, k_d: f64, n_samples: usize, with_power: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let cf = coeffs_arg(&coeffs)?;
        limits::check_n_samples(n_samples).map_err(err)?;
        kinematics::check_fourier(&cf, n, beta_r).map_err(err)?;
        let (s, sm) = py
            .detach(|| {
                let st = kinematics::sample_fourier(&cf, n, beta_r, n_samples);
                model::evaluate_with(&m.moth, &st, k_l, k_d, &m.consts, &m.opts, with_power)
            })
            .map_err(err)?;
        series_dict(py, s, &sm)
    })
}

/// Exact derivatives of the wingstroke means (forward mode): at the Fourier point `(coeffs,
/// n, beta_r, k_l, k_d)`, along the `P` directions `(dcoeffs[j], dn[j], dbeta_r[j], dk_l[j],
/// dk_d[j])`, and of the body's motion `body` (5,: v, p, q, r, roll; default zero) along
/// `dbody` (P, 5; default zero). Returns `{"outputs": names, "values": (17,), "jacobian":
/// (17, P)}`. `parallel`: on rayon's pool, or on the calling thread (the same result).
#[pyfunction]
#[pyo3(signature = (model, coeffs, n, beta_r, k_l, k_d, dcoeffs, dn, dbeta_r, dk_l, dk_d,
                    n_samples, with_power, parallel, body=None, dbody=None))]
#[allow(clippy::too_many_arguments)]
fn mean_jacobian<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, coeffs: PyReadonlyArray2<f64>, n: f64,
    beta_r: f64, k_l: f64, k_d: f64, dcoeffs: PyReadonlyArray3<f64>, dn: PyReadonlyArray1<f64>,
    dbeta_r: PyReadonlyArray1<f64>, dk_l: PyReadonlyArray1<f64>, dk_d: PyReadonlyArray1<f64>,
    n_samples: usize, with_power: bool, parallel: bool, body: Option<PyReadonlyArray1<f64>>,
    dbody: Option<PyReadonlyArray2<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let body = match &body {
            None => tangent::Body::default(),
            Some(b) => {
                let b = slice("body", b)?;
                let a: [f64; 5] = b.try_into().map_err(|_| {
                    input_err(format!(
                        "body must have 5 entries (v, p, q, r, roll), got {}",
                        b.len()
                    ))
                })?;
                tangent::Body::from_array(a)
            }
        };
        let pt = tangent::Point { coeffs: coeffs_arg(&coeffs)?, n, beta_r, k_l, k_d, body };
        let shape = dcoeffs.shape().to_vec();
        if shape[1] != N_VARS || shape[2] != N_COEFFS {
            return Err(input_err(format!("dcoeffs must have shape (P, 7, 7), got {shape:?}")));
        }
        let p = shape[0];
        if p > limits::MAX_DIRECTIONS {
            return Err(input_err(format!(
                "at most {} directions, got {p}",
                limits::MAX_DIRECTIONS
            )));
        }
        let a = dcoeffs.as_slice().map_err(|_| input_err("dcoeffs must be contiguous"))?;
        let (dn, db, dl, dd) = (
            slice("dn", &dn)?,
            slice("dbeta_r", &dbeta_r)?,
            slice("dk_L", &dk_l)?,
            slice("dk_D", &dk_d)?,
        );
        for (name, x) in [("dn", dn), ("dbeta_r", db), ("dk_L", dl), ("dk_D", dd)] {
            if x.len() != p {
                return Err(input_err(format!(
                    "{name} has {} entries but there are {p} directions",
                    x.len()
                )));
            }
        }
        let db5: Vec<f64> = match &dbody {
            None => vec![0.0; 5 * p],
            Some(x) => {
                if x.shape() != [p, 5] {
                    return Err(input_err(format!(
                        "dbody must have shape ({p}, 5), got {:?}",
                        x.shape()
                    )));
                }
                x.as_slice().map_err(|_| input_err("dbody must be contiguous"))?.to_vec()
            }
        };
        let dirs: Vec<tangent::Direction> = (0..p)
            .map(|j| {
                let c = coeffs_from(&a[j * N_VARS * N_COEFFS..(j + 1) * N_VARS * N_COEFFS]);
                let b: [f64; 5] = std::array::from_fn(|k| db5[5 * j + k]);
                tangent::Direction {
                    coeffs: c,
                    n: dn[j],
                    beta_r: db[j],
                    k_l: dl[j],
                    k_d: dd[j],
                    body: tangent::Body::from_array(b),
                }
            })
            .collect();
        let jac = py
            .detach(|| {
                tangent::jacobian(
                    &m.moth, &pt, &dirs, n_samples, &m.consts, &m.opts, with_power, parallel,
                )
            })
            .map_err(err)?;
        let flat: Vec<f64> =
            (0..tangent::N_OUT).flat_map(|q| jac.d.iter().map(move |d| d[q])).collect();
        let d = PyDict::new(py);
        d.set_item("outputs", tangent::OUTPUTS.to_vec())?;
        d.set_item("values", jac.value.to_vec().into_pyarray(py))?;
        d.set_item("jacobian", flat.into_pyarray(py).reshape([tangent::N_OUT, p])?)?;
        Ok(d)
    })
}

/// Sampled states `(7, 3, N)` (angles and speeds with their first and second derivatives).
fn states_arg(states: &PyReadonlyArray3<f64>, period: f64, beta_r: f64) -> PyResult<States> {
    let shape = states.shape().to_vec();
    if shape[0] != N_VARS || shape[1] != 3 {
        return Err(input_err(format!("states must have shape (7, 3, N), got {shape:?}")));
    }
    limits::check_n_samples(shape[2]).map_err(err)?;
    let data = states.as_slice().map_err(|_| input_err("states must be contiguous"))?.to_vec();
    States::from_data(data, period, beta_r).map_err(err)
}

/// The instantaneous loads at sampled states `(7, 3, N)` with the body's motion `body` (N, 5:
/// v, p, q, r, roll) at each sample, each wing in its own airflow (docs/model.md section 12):
/// `(N, 12)`, the wings' aerodynamic force and moment, their inertial force and the body's drag.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn sample_loads<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, states: PyReadonlyArray3<f64>, period: f64,
    beta_r: f64, k_l: f64, k_d: f64, body: PyReadonlyArray2<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let st = states_arg(&states, period, beta_r)?;
        let shape = body.shape().to_vec();
        if shape[1] != 5 {
            return Err(input_err(format!(
                "body must have shape (N, 5) (v, p, q, r, roll), got {shape:?}"
            )));
        }
        let b = body.as_slice().map_err(|_| input_err("body must be contiguous"))?;
        let bodies: Vec<tangent::Body> = b
            .chunks(5)
            .map(|c| tangent::Body::from_array([c[0], c[1], c[2], c[3], c[4]]))
            .collect();
        let rows = py
            .detach(|| tangent::sample_loads(&m.moth, &st, &bodies, k_l, k_d, &m.consts, &m.opts))
            .map_err(err)?;
        let n = rows.len();
        let flat: Vec<f64> = rows.into_iter().flatten().collect();
        let d = PyDict::new(py);
        d.set_item("loads", flat.into_pyarray(py).reshape([n, 12])?)?;
        Ok(d)
    })
}

/// One evaluation from sampled states (7, 3, N) over one period.
#[pyfunction]
#[pyo3(signature = (model, states, period, beta_r, k_l, k_d, with_power=true))]
#[allow(clippy::too_many_arguments)]
fn evaluate_states<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, states: PyReadonlyArray3<f64>, period: f64,
    beta_r: f64, k_l: f64, k_d: f64, with_power: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let st = states_arg(&states, period, beta_r)?;
        let (s, sm) = py
            .detach(|| model::evaluate_with(&m.moth, &st, k_l, k_d, &m.consts, &m.opts, with_power))
            .map_err(err)?;
        series_dict(py, s, &sm)
    })
}

/// Term forces and moments `(T, N, 3)` from sampled states (7, 3, N), with their names.
#[pyfunction]
fn term_forces<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, states: PyReadonlyArray3<f64>, period: f64,
    beta_r: f64, k_l: f64, k_d: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let st = states_arg(&states, period, beta_r)?;
        let out = py
            .detach(|| model::term_series(&m.moth, &st, k_l, k_d, &m.consts, &m.opts))
            .map_err(err)?;
        let d = PyDict::new(py);
        let t = model::N_TERMS;
        d.set_item("names", model::TERM_NAMES.to_vec())?;
        d.set_item("values", m.opts.aero.term_values().to_vec().into_pyarray(py))?;
        d.set_item("force", out.force.into_pyarray(py).reshape([t, out.n, 3])?)?;
        d.set_item("moment", out.moment.into_pyarray(py).reshape([t, out.n, 3])?)?;
        d.set_item("wagner_dscale", out.wagner_dscale.into_pyarray(py))?;
        Ok(d)
    })
}

/// Many evaluations (means only) of sampled states, each item its own `(7, 3, N_i)` array,
/// period and stroke-plane roll; in parallel, GIL released.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn evaluate_batch_states<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, states: Vec<PyReadonlyArray3<'py, f64>>,
    period: PyReadonlyArray1<f64>, beta_r: PyReadonlyArray1<f64>, k_l: PyReadonlyArray1<f64>,
    k_d: PyReadonlyArray1<f64>, with_power: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let b = states.len();
        limits::check_batch(b).map_err(err)?;
        let total = states
            .iter()
            .fold(0usize, |acc, s| acc.saturating_add(s.shape().get(2).copied().unwrap_or(0)));
        limits::check_batch_samples(total).map_err(err)?;
        let (period, beta_r, k_l, k_d) = (
            slice("period", &period)?,
            slice("beta_r", &beta_r)?,
            slice("k_L", &k_l)?,
            slice("k_D", &k_d)?,
        );
        for (name, x) in [("period", period), ("beta_r", beta_r), ("k_L", k_l), ("k_D", k_d)] {
            if x.len() != b {
                return Err(input_err(format!(
                    "{name} has {} entries but the batch has {b}",
                    x.len()
                )));
            }
        }
        let mut items = Vec::with_capacity(b);
        for (i, s) in states.iter().enumerate() {
            let st = states_arg(s, period[i], beta_r[i])
                .map_err(|e| input_err(format!("batch item {i}: {}", e.value(py))))?;
            items.push(StatesItem { states: st, k_l: k_l[i], k_d: k_d[i] });
        }
        let out = py
            .detach(|| {
                batch::evaluate_batch_states(&m.moth, &items, &m.consts, &m.opts, with_power)
            })
            .map_err(err)?;
        batch_dict(py, &out)
    })
}

/// Per-strip forces of the right wing from sampled states (7, 3, N).
#[pyfunction]
fn strip_forces<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, states: PyReadonlyArray3<f64>, period: f64,
    beta_r: f64, k_l: f64, k_d: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        limits::check_strip_samples(states.shape()[2], m.moth.strips.n_strips).map_err(err)?;
        let st = states_arg(&states, period, beta_r)?;
        let out = py
            .detach(|| model::strip_series(&m.moth, &st, k_l, k_d, &m.consts, &m.opts))
            .map_err(err)?;
        let (n, ns) = (out.n, out.n_strips);
        let d = PyDict::new(py);
        for (name, v) in [
            ("lift", out.lift),
            ("drag", out.drag),
            ("rotational", out.rotational),
            ("added_mass", out.added_mass),
        ] {
            d.set_item(name, v.into_pyarray(py).reshape([n, ns, 3])?)?;
        }
        d.set_item("alpha_e", out.alpha_e.into_pyarray(py).reshape([n, ns])?)?;
        Ok(d)
    })
}

/// Many evaluations (means only) for one moth, in parallel, GIL released.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn evaluate_batch<'py>(
    py: Python<'py>, model: &Bound<'py, PyModel>, coeffs: PyReadonlyArray3<f64>,
    n: PyReadonlyArray1<f64>, beta_r: PyReadonlyArray1<f64>, k_l: PyReadonlyArray1<f64>,
    k_d: PyReadonlyArray1<f64>, n_samples: usize, with_power: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let m = model.get();
        let shape = coeffs.shape().to_vec();
        if shape[1] != N_VARS || shape[2] != N_COEFFS {
            return Err(input_err(format!("coeffs must have shape (B, 7, 7), got {shape:?}")));
        }
        let b = shape[0];
        limits::check_batch(b).map_err(err)?;
        limits::check_n_samples(n_samples).map_err(err)?;
        let a = coeffs.as_slice().map_err(|_| input_err("coeffs must be contiguous"))?;
        let (n, beta_r, k_l, k_d) =
            (slice("n", &n)?, slice("beta_r", &beta_r)?, slice("k_L", &k_l)?, slice("k_D", &k_d)?);
        for (name, x) in [("n", n), ("beta_r", beta_r), ("k_L", k_l), ("k_D", k_d)] {
            if x.len() != b {
                return Err(input_err(format!(
                    "{name} has {} entries but the batch has {b}",
                    x.len()
                )));
            }
        }
        let params: Vec<Params> = (0..b)
            .map(|i| Params {
                coeffs: coeffs_from(&a[i * N_VARS * N_COEFFS..(i + 1) * N_VARS * N_COEFFS]),
                n: n[i],
                beta_r: beta_r[i],
                k_l: k_l[i],
                k_d: k_d[i],
            })
            .collect();
        let out = py
            .detach(|| {
                batch::evaluate_batch(&m.moth, &params, n_samples, &m.consts, &m.opts, with_power)
            })
            .map_err(err)?;
        batch_dict(py, &out)
    })
}

fn batch_dict<'py>(py: Python<'py>, out: &[Summary]) -> PyResult<Bound<'py, PyDict>> {
    let b = out.len();
    let d = PyDict::new(py);
    let vec3 = |f: fn(&Summary) -> nalgebra::Vector3<f64>| -> Vec<f64> {
        out.iter().flat_map(|s| f(s).as_slice().to_vec()).collect()
    };
    d.set_item("force_mean", vec3(|s| s.force()).into_pyarray(py).reshape([b, 3])?)?;
    d.set_item("moment_mean", vec3(|s| s.moment()).into_pyarray(py).reshape([b, 3])?)?;
    d.set_item("inertial_force_mean", vec3(|s| s.f_inr).into_pyarray(py).reshape([b, 3])?)?;
    d.set_item("body_drag_mean", vec3(|s| s.f_body).into_pyarray(py).reshape([b, 3])?)?;
    let col = |f: fn(&Summary) -> f64| out.iter().map(f).collect::<Vec<f64>>();
    d.set_item("profile", col(|s| s.p_pro).into_pyarray(py))?;
    d.set_item("induced", col(|s| s.p_ind).into_pyarray(py))?;
    d.set_item("parasite", col(|s| s.p_par).into_pyarray(py))?;
    d.set_item("total", col(|s| s.p_tot).into_pyarray(py))?;
    d.set_item("mean_abs_inertial_power", col(|s| s.p_inr_abs).into_pyarray(py))?;
    d.set_item(
        "induced_defined",
        out.iter().map(|s| s.induced_defined).collect::<Vec<bool>>().into_pyarray(py),
    )?;
    Ok(d)
}

/// The kernel's wing-to-body rotation `R_w^b` (for checking the conventions from Python).
#[pyfunction]
fn rotation_wb<'py>(
    py: Python<'py>, beta_r: f64, beta: f64, phi: f64, theta: f64,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let r = crate::frames::r_wb(beta_r, beta, phi, theta);
        let rows: Vec<f64> = (0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])).collect();
        Ok(rows.into_pyarray(py).reshape([3, 3])?.into_any())
    })
}

/// Body width `sqrt(6 m_b / (pi l_b rho_b))` [47] (m), from the body mass without the wings
/// (kg), the body length (m) and the body density (kg m^-3).
#[pyfunction]
fn body_width(body_mass: f64, length: f64, rho_body: f64) -> PyResult<f64> {
    guard(|| {
        for (name, x) in [("body_mass", body_mass), ("length", length), ("rho_body", rho_body)] {
            crate::error::check_scalar(name, x, true).map_err(err)?;
        }
        Ok(crate::power::body_width(body_mass, length, rho_body))
    })
}

/// The vector instruction sets the kernel can use on this CPU, narrowest first
/// (`"portable"`, `"avx2"`, `"avx512"`; see rust/src/simd/mod.rs).
#[pyfunction]
fn simd_levels() -> PyResult<Vec<&'static str>> {
    guard(|| Ok(crate::simd::available().into_iter().map(|l| l.name()).collect()))
}

/// The vector instruction set the kernel uses in this process: the CPU's widest, capped by the
/// environment variable `MOTHBEM_SIMD` (read once, at the first call into the kernel).
#[pyfunction]
fn simd_level() -> PyResult<&'static str> {
    guard(|| Ok(crate::simd::active().name()))
}

/// Number of threads rayon uses for batches.
#[pyfunction]
fn num_threads() -> PyResult<usize> {
    guard(|| Ok(rayon::current_num_threads()))
}

/// Panic inside the guard, for testing that a panic reaches Python as a `RuntimeError`.
#[pyfunction]
fn _panic_for_test(message: &str) -> PyResult<()> {
    guard(|| panic!("{message}"))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStripTable>()?;
    m.add_class::<PyModel>()?;
    m.add_class::<trim::PyTrimProblem>()?;
    m.add_function(wrap_pyfunction!(sample_fourier, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_fourier, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_states, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_batch_states, m)?)?;
    m.add_function(wrap_pyfunction!(term_forces, m)?)?;
    m.add_function(wrap_pyfunction!(mean_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(sample_loads, m)?)?;
    m.add_function(wrap_pyfunction!(num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(simd_levels, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_wb, m)?)?;
    m.add_function(wrap_pyfunction!(strip_forces, m)?)?;
    m.add_function(wrap_pyfunction!(body_width, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    let defaults = PyDict::new(m.py());
    for (name, x) in Constants::default().fields() {
        defaults.set_item(name, x)?;
    }
    m.add("DEFAULT_CONSTANTS", defaults)?;
    m.add("MAX_SAMPLES", limits::MAX_SAMPLES)?;
    m.add("MAX_STRIPS", limits::MAX_STRIPS)?;
    m.add("MAX_BATCH", limits::MAX_BATCH)?;
    m.add("MAX_STRIP_SAMPLES", limits::MAX_STRIP_SAMPLES)?;
    m.add("MAX_BATCH_SAMPLES", limits::MAX_BATCH_SAMPLES)?;
    Ok(())
}
