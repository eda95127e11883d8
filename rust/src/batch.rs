//! Many evaluations of one moth in one call, in parallel with rayon (the trim's fast path).

use crate::error::ModelError;
use crate::kinematics::{check_fourier, sample_fourier_into, Coeffs, PhaseTable, States};
use crate::model::{run_in, run_means_in, Constants, Moth, Options, Summary, Workspace};
use rayon::prelude::*;

/// One parameter set: Fourier kinematics (flight condition included in u, w), n, beta_r and
/// the trim factors.
#[derive(Debug, Clone, Copy)]
pub struct Params {
    pub coeffs: Coeffs,
    pub n: f64,
    pub beta_r: f64,
    pub k_l: f64,
    pub k_d: f64,
}

/// Evaluate every parameter set at `n_samples` phases; means only. Inputs are all checked
/// before any work; the first failing item is named by index. In parallel on rayon's pool;
/// one item runs on the calling thread (there is nothing to share, and handing it to the pool
/// only adds the latency of waking a worker).
pub fn evaluate_batch(
    moth: &Moth, params: &[Params], n_samples: usize, c: &Constants, o: &Options, with_power: bool,
) -> Result<Vec<Summary>, ModelError> {
    evaluate_batch_with(moth, params, n_samples, c, o, with_power, false)
}

/// [`evaluate_batch`]; with `split_one`, a batch of one item has its samples' two parts side by
/// side on rayon's pool ([`crate::model::run_means_in`]: the same bits), for a caller that
/// evaluates one point at a time with the cores otherwise idle (a trim of one worker).
pub fn evaluate_batch_with(
    moth: &Moth, params: &[Params], n_samples: usize, c: &Constants, o: &Options, with_power: bool,
    split_one: bool,
) -> Result<Vec<Summary>, ModelError> {
    crate::limits::check_batch(params.len())?;
    crate::limits::check_n_samples(n_samples)?;
    c.check()?;
    for (i, p) in params.iter().enumerate() {
        check_fourier(&p.coeffs, p.n, p.beta_r)
            .and_then(|_| crate::error::check_scalar("k_L", p.k_l, false))
            .and_then(|_| crate::error::check_scalar("k_D", p.k_d, false))
            .map_err(|e| ModelError(format!("batch item {i}: {e}")))?;
    }
    let table = PhaseTable::new(n_samples);
    // One set of buffers per worker: the items allocate nothing.
    let init = || (States::zeros(n_samples, 1.0, 0.0), Workspace::new(moth));
    let item = |(st, ws): &mut (States, Workspace), (i, p): (usize, &Params)| {
        sample_fourier_into(&p.coeffs, p.n, p.beta_r, &table, st);
        let split = split_one && params.len() == 1;
        run_means_in(moth, st, p.k_l, p.k_d, c, o, with_power, ws, split)
            .map_err(|e| ModelError(format!("batch item {i}: {e}")))
    };
    if params.len() == 1 {
        return params.iter().enumerate().map(|x| item(&mut init(), x)).collect();
    }
    params.par_iter().enumerate().map_init(init, item).collect()
}

/// One sampled-states item of a batch: its states (any number of samples, any harmonic
/// content) and trim factors.
#[derive(Debug, Clone)]
pub struct StatesItem {
    pub states: States,
    pub k_l: f64,
    pub k_d: f64,
}

/// Evaluate every sampled-states item (means only), in parallel (one item on the calling
/// thread). The states were checked when built ([`States::from_data`]); the trim factors are
/// checked here, before any work.
pub fn evaluate_batch_states(
    moth: &Moth, items: &[StatesItem], c: &Constants, o: &Options, with_power: bool,
) -> Result<Vec<Summary>, ModelError> {
    crate::limits::check_batch(items.len())?;
    crate::limits::check_batch_samples(items.iter().map(|x| x.states.n).sum())?;
    c.check()?;
    for (i, p) in items.iter().enumerate() {
        crate::error::check_scalar("k_L", p.k_l, false)
            .and_then(|_| crate::error::check_scalar("k_D", p.k_d, false))
            .map_err(|e| ModelError(format!("batch item {i}: {e}")))?;
    }
    let item = |ws: &mut Workspace, (i, p): (usize, &StatesItem)| {
        run_in(moth, &p.states, p.k_l, p.k_d, c, o, with_power, ws, |_, _| {})
            .map_err(|e| ModelError(format!("batch item {i}: {e}")))
    };
    if items.len() == 1 {
        return items.iter().enumerate().map(|x| item(&mut Workspace::new(moth), x)).collect();
    }
    items.par_iter().enumerate().map_init(|| Workspace::new(moth), item).collect()
}
