//! Wagner's lift growth (R. T. Jones 1940): the factors of the lift at each sample.
use super::*;

/// R. T. Jones' (1940) approximation of Wagner's function, `s` in semichords.
pub fn wagner_jones<T: crate::real::Real>(s: T) -> T {
    T::from(1.0) - (s * -0.0455).exp() * 0.165 - (s * -0.3).exp() * 0.335
}

/// The Wagner factor `Phi(s / scale)` at every sample (docs/model.md section 4.8): `s` is the
/// distance travelled by the strip at `r2` (the full airflow's `|V|` there, integrated by the
/// trapezoidal rule over the samples) since the last stroke reversal, in semichords of the
/// mean chord. A reversal is a change of sign of phi' between two samples, placed by linear
/// interpolation of phi'; without one (a wing revolving one way) the factor is 1.
pub(super) fn wagner_factors(cx: &Ctx, st: &States, scale: f64) -> Vec<f64> {
    match wagner_distances(cx, st) {
        Some(x) => x.iter().map(|xi| wagner_jones(xi / scale)).collect(),
        None => vec![1.0; st.n],
    }
}

/// `d ln Phi(x / scale) / d scale` at every sample (0 without a reversal): the derivative of
/// each sample's Wagner factor, relative to it, in the time-scale factor (the calibration's
/// nonlinear coefficient), from `Phi'(u) = 0.165 0.0455 exp(-0.0455 u) + 0.335 0.3 exp(-0.3 u)`.
pub(super) fn wagner_scale_slopes(cx: &Ctx, st: &States, scale: f64) -> Vec<f64> {
    let Some(x) = wagner_distances(cx, st) else {
        return vec![0.0; st.n];
    };
    x.iter()
        .map(|xi| {
            let u = xi / scale;
            let dphi = 0.165 * 0.0455 * (-0.0455 * u).exp() + 0.335 * 0.3 * (-0.3 * u).exp();
            -u / scale * dphi / wagner_jones(u)
        })
        .collect()
}

/// The distance travelled by the strip at `r2` since the last stroke reversal, in semichords
/// of the mean chord, at every sample (the Wagner factors' argument before the time-scale
/// factor); `None` without a reversal (a wing revolving one way). See [`wagner_factors`].
pub(super) fn wagner_distances(cx: &Ctx, st: &States) -> Option<Vec<f64>> {
    let n = st.n;
    let tab = &cx.moth.strips;
    let dt = st.period / n as f64;
    let semichord = 0.5 * tab.mean_chord();
    let gk = Kc::new(cx).geom;
    let speed: Vec<f64> = (0..n)
        .map(|i| {
            let ws = wing_state(&gk, &st.at(i));
            (ws.a_full + ws.b_full * tab.r2).norm()
        })
        .collect();
    wagner_distances_of(&speed, st.get(PHI, 1), dt, semichord)
}

/// [`wagner_distances`] from the speed at `r2` and phi' at each sample, the time step `dt` and
/// the semichord (at any scalar type: [`crate::tangent`] differentiates it).
pub(crate) fn wagner_distances_of<T: crate::real::Real>(
    speed: &[T], dphi: &[T], dt: T, semichord: f64,
) -> Option<Vec<T>> {
    let n = speed.len();
    let rev = |i: usize| (dphi[(i + n - 1) % n].re() > 0.0) != (dphi[i].re() > 0.0);
    let i0 = (0..n).find(|&i| n > 1 && rev(i))?;
    let mut out = vec![T::from(0.0); n];
    let mut s = T::from(0.0);
    for k in 0..n {
        let i = (i0 + k) % n;
        let im = (i + n - 1) % n;
        let step = (speed[im] + speed[i]) * dt * 0.5;
        if rev(i) {
            let (p, q) = (dphi[im], dphi[i]);
            // where phi' crosses zero between the two samples, by linear interpolation
            let f = if p.re() != q.re() { p / (p - q) } else { T::from(0.0) };
            let f = if f.re() < 0.0 {
                T::from(0.0)
            } else if f.re() > 1.0 {
                T::from(1.0)
            } else {
                f
            };
            s = (T::from(1.0) - f) * step;
        } else {
            s += step;
        }
        out[i] = s / semichord;
    }
    Some(out)
}
