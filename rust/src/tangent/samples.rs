//! The generic evaluation's instantaneous loads at sampled states, with the body's motion given
//! per sample (docs/model.md section 12): the six-degree-of-freedom simulation's input. Each
//! wing is evaluated in its own airflow, by the same `step` as the means.
use super::*;
use crate::kinematics::States;

/// One sample's loads in `b`: the wings' aerodynamic force (N) and moment about the COM (N m),
/// the wings' inertial force and the body's drag (N).
pub type SampleLoads = [f64; 12];

/// The loads at each sample of `st`, the body moving at `body[i]` at sample `i`.
///
/// Checks the inputs before any work; the Wagner delay is refused (it needs the whole
/// wingstroke's history, which instantaneous loads do not have).
#[allow(clippy::too_many_arguments)]
pub fn sample_loads(
    moth: &Moth, st: &States, body: &[Body], k_l: f64, k_d: f64, c: &Constants, o: &Options,
) -> Result<Vec<SampleLoads>, ModelError> {
    if body.len() != st.n {
        bail!("body has {} samples but the states have {}", body.len(), st.n);
    }
    for b in body {
        b.check()?;
    }
    check_scalar("k_L", k_l, false)?;
    check_scalar("k_D", k_d, false)?;
    c.check()?;
    o.aero.check()?;
    if o.aero.wagner.is_some() {
        bail!("the Wagner delay depends on the whole wingstroke: instantaneous loads need a set without it");
    }
    let weights = GradWeights::new(&moth.strips);
    let rest = BodyT::seed(&Body::default(), &[]);
    let mut cx = Ctx::new(moth, &weights, c, o, st.beta_r, (k_l, k_d), rest, None, false);
    let mut gt = GradTables::new(&weights);
    let mut out = Vec::with_capacity(st.n);
    for (i, b) in body.iter().enumerate() {
        let mut motion = BodyT::seed(b, &[]);
        (motion.lateral, motion.active) = (true, true);
        cx.body = motion;
        let acc = step(&cx, i, &st.at(i), &mut gt);
        let (f, m, fi, fb) = (acc.force, acc.moment, acc.f_inr, acc.f_body);
        let row = [f.x, f.y, f.z, m.x, m.y, m.z, fi.x, fi.y, fi.z, fb.x, fb.y, fb.z];
        if !row.iter().all(|x| x.is_finite()) {
            bail!(
                "the model produced a non-finite load at sample {i}; check the inputs' magnitudes"
            );
        }
        out.push(row);
    }
    Ok(out)
}
