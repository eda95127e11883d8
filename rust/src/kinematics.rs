//! Kinematic states over one wingstroke (docs/model.md section 2).
//!
//! Seven parameters, in this order: chi, beta, phi, theta, alpha (rad), u, w (m/s). For each,
//! the value and its first and second time derivatives at `N` equally spaced phases of one
//! period, laid out as `[variable][derivative][sample]` (the numpy array `(7, 3, N)`).

use crate::bail;
use crate::error::{check_finite, check_scalar, ModelError};
use std::f64::consts::PI;

pub const N_VARS: usize = 7;
pub const N_COEFFS: usize = 7;
pub const ORDER: usize = 3;

pub const CHI: usize = 0;
pub const BETA: usize = 1;
pub const PHI: usize = 2;
pub const THETA: usize = 3;
pub const ALPHA: usize = 4;
pub const U: usize = 5;
pub const W: usize = 6;

pub const VAR_NAMES: [&str; N_VARS] = ["chi", "beta", "phi", "theta", "alpha", "u", "w"];

/// Fourier coefficients `[a0, a1, a2, a3, b1, b2, b3]` per parameter.
pub type Coeffs = [[f64; N_COEFFS]; N_VARS];

/// Sampled states of one wingstroke.
#[derive(Debug, Clone)]
pub struct States {
    /// Number of samples.
    pub n: usize,
    /// The period the samples cover, s.
    pub period: f64,
    /// Stroke-plane roll, rad.
    pub beta_r: f64,
    /// `[var][deriv][sample]`, length `7 * 3 * n`.
    pub data: Vec<f64>,
    /// The exact peak-to-peak of phi over the period, when the states come from a Fourier
    /// series (docs/model.md section 2); `None` for sampled states, whose p-p is over the samples.
    pub phi_pp_exact: Option<f64>,
}

impl States {
    /// Zeroed states for `n` samples.
    pub fn zeros(n: usize, period: f64, beta_r: f64) -> Self {
        States { n, period, beta_r, data: vec![0.0; N_VARS * 3 * n], phi_pp_exact: None }
    }

    /// Wrap a `(7, 3, n)` array, checking its size and values.
    pub fn from_data(data: Vec<f64>, period: f64, beta_r: f64) -> Result<Self, ModelError> {
        if data.is_empty() || !data.len().is_multiple_of(N_VARS * 3) {
            bail!("states must have shape (7, 3, N) with N >= 1, got {} values", data.len());
        }
        crate::limits::check_n_samples(data.len() / (N_VARS * 3))?;
        check_scalar("period", period, true)?;
        check_scalar("beta_r", beta_r, false)?;
        let n = data.len() / (N_VARS * 3);
        let s = States { n, period, beta_r, data, phi_pp_exact: None };
        for v in 0..N_VARS {
            for d in 0..3 {
                check_finite(format_args!("states[{:?}][{d}]", VAR_NAMES[v]), s.get(v, d))?;
            }
        }
        Ok(s)
    }

    /// Samples of variable `var`'s `deriv`-th derivative.
    #[inline]
    pub fn get(&self, var: usize, deriv: usize) -> &[f64] {
        let o = (var * 3 + deriv) * self.n;
        &self.data[o..o + self.n]
    }

    /// The state at sample `i`.
    #[inline]
    pub fn at(&self, i: usize) -> State {
        State::from_rows(|row| self.data[row * self.n + i])
    }

    /// Plain mean of a variable's samples: eight partial sums (the `j`-th of samples `j`,
    /// `j + 8`, ...), then added in order, so the sum is not one chain of dependent additions.
    pub fn mean(&self, var: usize) -> f64 {
        let x = self.get(var, 0);
        let blocks = x.chunks_exact(8);
        let rest = blocks.remainder();
        let mut part = [0.0; 8];
        for b in blocks {
            for (p, v) in part.iter_mut().zip(b) {
                *p += v;
            }
        }
        let sum = part.iter().chain(rest).fold(0.0, |a, v| a + v);
        sum / self.n as f64
    }

    /// Peak-to-peak of phi: exact for Fourier series, over the samples otherwise.
    pub fn phi_pp(&self) -> f64 {
        self.phi_pp_exact.unwrap_or_else(|| self.peak_to_peak(PHI))
    }

    /// `max - min` of a variable's samples.
    pub fn peak_to_peak(&self, var: usize) -> f64 {
        let x = self.get(var, 0);
        let (lo, hi) =
            x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
        hi - lo
    }
}

/// The kinematic state at one instant (angles rad, rates rad/s, speeds m/s), at any scalar
/// type ([`crate::real::Real`]: `f64` in the kernel, dual numbers in [`crate::tangent`]).
///
/// The last five are the body's lateral motion as one wing sees it (set by
/// `tangent::body::moved`; zero in the kernel's samples, which are symmetric): `chi''`, the
/// side-slip speed, the roll and yaw rates and the yaw rate's derivative.
#[derive(Debug, Clone, Copy, Default)]
pub struct State<T = f64> {
    pub chi: T,
    pub dchi: T,
    pub beta: T,
    pub dbeta: T,
    pub ddbeta: T,
    pub phi: T,
    pub dphi: T,
    pub ddphi: T,
    pub theta: T,
    pub dtheta: T,
    pub ddtheta: T,
    pub alpha: T,
    pub dalpha: T,
    pub ddalpha: T,
    pub u: T,
    pub w: T,
    pub ddchi: T,
    pub v: T,
    pub p: T,
    pub r: T,
    pub dr: T,
}

impl State {
    /// The state from its series' values at one instant, `row(var * 3 + deriv)` (the row
    /// layout of [`States`]); no lateral motion.
    #[inline(always)]
    pub fn from_rows(row: impl Fn(usize) -> f64) -> State {
        let g = |v: usize, d: usize| row(v * 3 + d);
        State {
            chi: g(CHI, 0),
            dchi: g(CHI, 1),
            beta: g(BETA, 0),
            dbeta: g(BETA, 1),
            ddbeta: g(BETA, 2),
            phi: g(PHI, 0),
            dphi: g(PHI, 1),
            ddphi: g(PHI, 2),
            theta: g(THETA, 0),
            dtheta: g(THETA, 1),
            ddtheta: g(THETA, 2),
            alpha: g(ALPHA, 0),
            dalpha: g(ALPHA, 1),
            ddalpha: g(ALPHA, 2),
            u: g(U, 0),
            w: g(W, 0),
            ddchi: g(CHI, 2),
            v: 0.0,
            p: 0.0,
            r: 0.0,
            dr: 0.0,
        }
    }
}

/// `cos(k * 2 pi i / N)` and `sin(...)` for k = 1..3, i = 0..N: independent of the frequency,
/// so one table serves a whole batch.
#[derive(Debug, Clone)]
pub struct PhaseTable {
    pub n: usize,
    /// `[k-1][i]`
    pub cos: [Vec<f64>; ORDER],
    pub sin: [Vec<f64>; ORDER],
}

impl PhaseTable {
    /// `cos` and `sin` of `2 pi k i / n`: one `sin_cos` per phase, the harmonics by reducing
    /// `k i` modulo `n` (exact in integers, so harmonic k's values are harmonic 1's, reordered).
    pub fn new(n: usize) -> Self {
        let (s1, c1): (Vec<f64>, Vec<f64>) =
            (0..n).map(|m| (2.0 * PI * m as f64 / n as f64).sin_cos()).unzip();
        let pick = |k: usize, t: &[f64]| -> Vec<f64> { (0..n).map(|i| t[(k * i) % n]).collect() };
        PhaseTable {
            n,
            cos: [pick(1, &c1), pick(2, &c1), pick(3, &c1)],
            sin: [pick(1, &s1), pick(2, &s1), pick(3, &s1)],
        }
    }
}

/// Check a Fourier parameter set.
pub fn check_fourier(coeffs: &Coeffs, n_hz: f64, beta_r: f64) -> Result<(), ModelError> {
    check_scalar("n", n_hz, true)?;
    check_scalar("beta_r", beta_r, false)?;
    for (v, row) in coeffs.iter().enumerate() {
        check_finite(format_args!("coeffs[{:?}]", VAR_NAMES[v]), row)?;
    }
    Ok(())
}

/// Sample Fourier series at `t_i = i / (n N)` into `out` (whose `n` must equal `table.n`),
/// with analytic derivatives. Allocation-free.
pub fn sample_fourier_into(
    coeffs: &Coeffs, n_hz: f64, beta_r: f64, table: &PhaseTable, out: &mut States,
) {
    debug_assert_eq!(out.n, table.n);
    out.period = 1.0 / n_hz;
    out.beta_r = beta_r;
    // compiled for the active vector level (no fused operations: the same bits at each)
    crate::simd::run_kernel_active(Sampling { coeffs, n_hz, table, out });
    out.phi_pp_exact = Some(peak_to_peak_exact(&coeffs[PHI], n_hz, out.get(PHI, 0)));
}

/// The factors of one output row of [`sample_series`]: `a0` (the mean, for the value only) and
/// `(C_1, C_2, C_3, S_1, S_2, S_3)`.
type RowFactors = [f64; 1 + 2 * ORDER];

/// The 21 rows' factors: for derivative d of a series, `(C, S)` = `(a_k, b_k)`,
/// `w_k (b_k, -a_k)`, `-w_k^2 (a_k, b_k)` (d/dt of `cos(w t)` is `-w sin`, of `sin(w t)`
/// `w cos`).
fn row_factors(coeffs: &Coeffs, n_hz: f64) -> [RowFactors; 3 * N_VARS] {
    let mut rows = [[0.0; 1 + 2 * ORDER]; 3 * N_VARS];
    for (v, c) in coeffs.iter().enumerate() {
        let [f0, f1, f2] = &mut rows[3 * v..3 * v + 3] else { unreachable!() };
        f0[0] = c[0];
        for k in 0..ORDER {
            let wk = 2.0 * PI * (k + 1) as f64 * n_hz;
            let (ak, bk) = (c[1 + k], c[1 + ORDER + k]);
            (f0[1 + k], f0[1 + ORDER + k]) = (ak, bk);
            (f1[1 + k], f1[1 + ORDER + k]) = (wk * bk, -wk * ak);
            (f2[1 + k], f2[1 + ORDER + k]) = (-wk * wk * ak, -wk * wk * bk);
        }
    }
    rows
}

/// One row's value at a phase: `a0 + sum_k (C_k cos_k + S_k sin_k)`, summed in the order
/// k = 1, 2, 3 (`h`: the phase's `cos_1, cos_2, cos_3, sin_1, sin_2, sin_3`).
#[inline(always)]
fn row_value(f: &RowFactors, h: [f64; 2 * ORDER]) -> f64 {
    let t1 = f[1] * h[0] + f[4] * h[3];
    let t2 = f[2] * h[1] + f[5] * h[4];
    let t3 = f[3] * h[2] + f[6] * h[5];
    ((f[0] + t1) + t2) + t3
}

/// The series' values and two derivatives ([`row_factors`], [`row_value`]), in blocks of 8
/// phases: the block's six harmonics loaded once for all 21 rows (a row at a time over every
/// phase re-read the table 21 times).
#[inline(always)]
fn sample_series(coeffs: &Coeffs, n_hz: f64, table: &PhaseTable, out: &mut States) {
    const B: usize = 8;
    let n = table.n;
    let rows = row_factors(coeffs, n_hz);
    let cols =
        [&table.cos[0], &table.cos[1], &table.cos[2], &table.sin[0], &table.sin[1], &table.sin[2]];
    let whole = n - n % B;
    for i0 in (0..whole).step_by(B) {
        let mut h = [[0.0; B]; 2 * ORDER];
        for (hk, col) in h.iter_mut().zip(cols) {
            hk.copy_from_slice(&col[i0..i0 + B]);
        }
        for (f, o) in rows.iter().zip(out.data.chunks_exact_mut(n)) {
            let o: &mut [f64; B] = (&mut o[i0..i0 + B]).try_into().unwrap();
            *o = std::array::from_fn(|j| row_value(f, std::array::from_fn(|k| h[k][j])));
        }
    }
    for i in whole..n {
        let h = std::array::from_fn(|k| cols[k][i]);
        for (f, o) in rows.iter().zip(out.data.chunks_exact_mut(n)) {
            o[i] = row_value(f, h);
        }
    }
}

/// [`sample_series`]'s arguments, as the work [`crate::simd::run_kernel`] compiles per level.
struct Sampling<'a> {
    coeffs: &'a Coeffs,
    n_hz: f64,
    table: &'a PhaseTable,
    out: &'a mut States,
}

impl crate::simd::Kernel for Sampling<'_> {
    type Out = ();
    #[inline(always)]
    fn run(self) {
        sample_series(self.coeffs, self.n_hz, self.table, self.out)
    }
}

/// [`extrema_on_grid`] as the work [`crate::simd::run_kernel`] compiles per level.
struct Extrema<'a>(&'a [f64; N_COEFFS]);

impl crate::simd::Kernel for Extrema<'_> {
    type Out = ((f64, f64), (f64, f64));
    #[inline(always)]
    fn run(self) -> Self::Out {
        extrema_on_grid(self.0)
    }
}

/// The sines and cosines of a series' three harmonics at the phase `2 pi n_hz t`: the first's
/// from one `sin_cos`, the second's and third's by the double- and triple-angle formulas
/// (within a few ulp).
#[inline]
fn harmonics(n_hz: f64, t: f64) -> [(f64, f64); ORDER] {
    let (s1, c1) = (2.0 * PI * n_hz * t).sin_cos();
    let s1sq = s1 * s1;
    [
        (s1, c1),
        (2.0 * s1 * c1, 1.0 - 2.0 * s1sq),
        (s1 * (3.0 - 4.0 * s1sq), c1 * (1.0 - 4.0 * s1sq)),
    ]
}

/// A series' value and first and second time derivatives at time `t` (s).
pub fn series_at(c: &[f64; N_COEFFS], n_hz: f64, t: f64) -> (f64, f64, f64) {
    series_from(c, n_hz, &harmonics(n_hz, t))
}

/// [`series_at`] from the harmonics' sines and cosines `h` ([`harmonics`]).
#[inline(always)]
fn series_from(c: &[f64; N_COEFFS], n_hz: f64, h: &[(f64, f64); ORDER]) -> (f64, f64, f64) {
    let (mut x, mut dx, mut ddx) = (c[0], 0.0, 0.0);
    for (k, &(sn, cs)) in h.iter().enumerate() {
        let wk = 2.0 * PI * (k + 1) as f64 * n_hz;
        let (ak, bk) = (c[1 + k], c[1 + ORDER + k]);
        let v = ak * cs + bk * sn;
        x += v;
        dx += wk * (bk * cs - ak * sn);
        ddx -= wk * wk * v;
    }
    (x, dx, ddx)
}

/// Phases of the grid that [`extremum`] refines.
pub const EXTREMUM_GRID: usize = 256;

/// The harmonics at the grid's phases `i / EXTREMUM_GRID` (periods), computed once, one row
/// per `cos_k` then per `sin_k` (k = 1, 2, 3): the same numbers as [`series_at`]'s at those
/// phases, without a `sin_cos` per point and call.
fn grid_harmonics() -> &'static [[f64; EXTREMUM_GRID]; 2 * ORDER] {
    static GRID: std::sync::OnceLock<[[f64; EXTREMUM_GRID]; 2 * ORDER]> =
        std::sync::OnceLock::new();
    GRID.get_or_init(|| {
        let mut g = [[0.0; EXTREMUM_GRID]; 2 * ORDER];
        for i in 0..EXTREMUM_GRID {
            for (k, (sn, cs)) in
                harmonics(1.0, i as f64 / EXTREMUM_GRID as f64).into_iter().enumerate()
            {
                (g[k][i], g[ORDER + k][i]) = (cs, sn);
            }
        }
        g
    })
}

/// A series' values on the extremum grid: [`series_from`]'s value there (the same sum in the
/// same order), so [`series_at`]'s, bit for bit; a loop over the grid, which vectorises.
#[inline(always)]
fn grid_values(c: &[f64; N_COEFFS]) -> [f64; EXTREMUM_GRID] {
    let g = grid_harmonics();
    let mut x = [c[0]; EXTREMUM_GRID];
    for k in 0..ORDER {
        let (ak, bk, cs, sn) = (c[1 + k], c[1 + ORDER + k], &g[k], &g[ORDER + k]);
        for i in 0..EXTREMUM_GRID {
            x[i] += ak * cs[i] + bk * sn[i];
        }
    }
    x
}

/// The grid points that are local maxima of `x` on the periodic grid (`x[i] > x[i - 1]` and
/// `x[i] >= x[i + 1]`), as bits (point `i` is bit `i % 64` of word `i / 64`).
fn local_maxima(x: &[f64; EXTREMUM_GRID]) -> [u64; EXTREMUM_GRID / 64] {
    let m = EXTREMUM_GRID;
    std::array::from_fn(|w| {
        (0..64).fold(0u64, |bits, j| {
            let i = 64 * w + j;
            let (l, r) = (x[(i + m - 1) % m], x[(i + 1) % m]);
            bits | (((x[i] > l) & (x[i] >= r)) as u64) << j
        })
    })
}

/// The set bits of `words` in increasing order (see [`local_maxima`]).
fn set_bits(words: [u64; EXTREMUM_GRID / 64]) -> impl Iterator<Item = usize> {
    words.into_iter().enumerate().flat_map(|(w, mut b)| {
        std::iter::from_fn(move || {
            (b != 0).then(|| {
                let j = b.trailing_zeros() as usize;
                b &= b - 1;
                64 * w + j
            })
        })
    })
}

/// Phase (in periods) and value of a series' maximum (`sign = 1`) or minimum (`-1`) over one
/// period: the one definition of a series' extremum, the same as Python's
/// `mothbem.conventions.fourier.extremum` (tested on both sides). The grid of
/// [`EXTREMUM_GRID`] phases, whose best point and other local maxima of `sign x` are each
/// refined by four Newton steps on the analytic derivative (each clipped to one grid spacing,
/// none where the series is not concave); a refined point replaces its grid point only if it is
/// at least as good, and the best candidate wins (the grid's best on a tie). Independent of the
/// samples an evaluation takes and of `n`.
pub fn extremum(c: &[f64; N_COEFFS], sign: f64) -> (f64, f64) {
    extremum_on(c, sign, &grid_values(c))
}

/// The maximum and the minimum of [`extremum`], from one evaluation of the grid (compiled for
/// AVX-512 too, chosen at run time: the same operations, so the same bits).
pub fn extrema(c: &[f64; N_COEFFS]) -> ((f64, f64), (f64, f64)) {
    // AVX-512 only: the grid's 256 points in 8-lane registers (AVX2 measured no faster)
    crate::simd::run_kernel_from(crate::simd::Level::Avx512, Extrema(c))
}

#[inline(always)]
fn extrema_on_grid(c: &[f64; N_COEFFS]) -> ((f64, f64), (f64, f64)) {
    let v = grid_values(c);
    (extremum_on(c, 1.0, &v), extremum_on(c, -1.0, &v))
}

/// [`extremum`] from the series' grid values `v` ([`grid_values`]; finite).
///
/// The grid's best point (the first of its maximum) is a local maximum or point 0: every
/// earlier point is lower, so it beats its left neighbour unless that neighbour comes after
/// it, which only point 0's (point 255) does. So it is found among those: the same point as a
/// search of the whole grid.
#[inline(always)]
fn extremum_on(c: &[f64; N_COEFFS], sign: f64, v: &[f64; EXTREMUM_GRID]) -> (f64, f64) {
    let h = 1.0 / EXTREMUM_GRID as f64;
    let x: [f64; EXTREMUM_GRID] = std::array::from_fn(|i| sign * v[i]);
    let refine = |i: usize| -> (f64, f64) {
        let mut s = i as f64 * h;
        for _ in 0..4 {
            let (_, d1, d2) = series_at(c, 1.0, s);
            let (d1, d2) = (sign * d1, sign * d2);
            let step = if d2 < 0.0 { -d1 / d2 } else { 0.0 };
            s += step.clamp(-h, h);
        }
        let v = sign * series_at(c, 1.0, s).0;
        if v >= x[i] {
            (s, v)
        } else {
            (i as f64 * h, x[i])
        }
    };
    let peaks = local_maxima(&x);
    let top = set_bits(peaks).fold(0, |b, i| if x[i] > x[b] { i } else { b });
    let mut best = refine(top);
    for i in set_bits(peaks).filter(|&i| i != top) {
        let cand = refine(i);
        if cand.1 > best.1 {
            best = cand;
        }
    }
    (best.0, sign * best.1)
}

/// Exact `max - min` of a series over one period, from [`extremum`] (`_samples` and `n_hz`
/// do not enter: the p-p is that of the waveform).
pub fn peak_to_peak_exact(c: &[f64; N_COEFFS], _n_hz: f64, _samples: &[f64]) -> f64 {
    let (hi, lo) = extrema(c);
    hi.1 - lo.1
}

/// [`sample_fourier`] after checking the parameters and `n_samples` (before allocating).
pub fn try_sample_fourier(
    coeffs: &Coeffs, n_hz: f64, beta_r: f64, n_samples: usize,
) -> Result<States, ModelError> {
    crate::limits::check_n_samples(n_samples)?;
    check_fourier(coeffs, n_hz, beta_r)?;
    Ok(sample_fourier(coeffs, n_hz, beta_r, n_samples))
}

/// Sample Fourier series at `n_samples` phases (allocating).
pub fn sample_fourier(coeffs: &Coeffs, n_hz: f64, beta_r: f64, n_samples: usize) -> States {
    let table = PhaseTable::new(n_samples);
    let mut s = States::zeros(n_samples, 1.0 / n_hz, beta_r);
    sample_fourier_into(coeffs, n_hz, beta_r, &table, &mut s);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn a_double_minimum_between_coarse_samples_is_found() {
        // phi = 0.5 + 0.809 cos + 0.049 cos 2 - 0.068 cos 3: twin minima at phases 0.4927 and
        // 0.5073 with a bump between, where 64 samples alone gave a p-p short by 7e-7 (found by
        // the oracle tests). Brute force on 2^22 phases: 1.480469789225722.
        let c = [0.5, 0.80859375, 0.048828125, -0.068359375, 0.0, 0.0, 0.0];
        let (s_min, _) = extremum(&c, -1.0);
        assert!((s_min - 0.49266).abs() < 1e-4 || (s_min - 0.50734).abs() < 1e-4, "{s_min}");
        for nn in [16, 64, 512] {
            let st = sample_fourier(
                &{
                    let mut k = [[0.0; 7]; 7];
                    k[PHI] = c;
                    k
                },
                25.0,
                0.0,
                nn,
            );
            assert_relative_eq!(st.phi_pp(), 1.480469789225722, epsilon = 1e-13);
        }
    }

    proptest! {
        #[test]
        fn derivatives_match_finite_differences(c in proptest::array::uniform7(-1.0f64..1.0), n in 1.0f64..80.0) {
            let mut coeffs = [[0.0; 7]; 7];
            coeffs[PHI] = c;
            let nn = 4096;
            let s = sample_fourier(&coeffs, n, 0.0, nn);
            let x = s.get(PHI, 0);
            let dx = s.get(PHI, 1);
            let ddx = s.get(PHI, 2);
            let dt = 1.0 / (n * nn as f64);
            let scale1 = 2.0 * PI * 3.0 * n * 7.0;
            for i in (1..nn - 1).step_by(97) {
                let fd1 = (x[i + 1] - x[i - 1]) / (2.0 * dt);
                let fd2 = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / (dt * dt);
                prop_assert!((fd1 - dx[i]).abs() < 1e-4 * scale1);
                prop_assert!((fd2 - ddx[i]).abs() < 1e-3 * scale1 * 2.0 * PI * 3.0 * n);
            }
            // first sample is the series at t = 0: a0 + a1 + a2 + a3
            assert_relative_eq!(x[0], c[0] + c[1] + c[2] + c[3], epsilon = 1e-12);
        }

        #[test]
        fn exact_peak_to_peak_beats_any_fine_grid(c in proptest::array::uniform7(-1.0f64..1.0), n in 1.0f64..80.0) {
            let mut coeffs = [[0.0; 7]; 7];
            coeffs[PHI] = c;
            let coarse = sample_fourier(&coeffs, n, 0.0, 64);
            let pp = coarse.phi_pp();
            // brute force on a grid 4096x finer: never larger, and within its own error
            let fine = 262_144;
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..fine {
                let (x, _, _) = series_at(&c, n, i as f64 / (n * fine as f64));
                lo = lo.min(x);
                hi = hi.max(x);
            }
            let amp: f64 = c[1..].iter().map(|a| a.abs()).sum();
            prop_assert!(pp >= hi - lo - 1e-13);
            prop_assert!(pp - (hi - lo) <= amp * 1e-8);
        }

        #[test]
        fn extremum_grid_is_series_at_bit_for_bit(c in proptest::array::uniform7(-1.0f64..1.0)) {
            // the precomputed grid against series_at at the grid's phases
            let v = grid_values(&c);
            let h = 1.0 / EXTREMUM_GRID as f64;
            for (i, &vi) in v.iter().enumerate() {
                prop_assert_eq!(vi.to_bits(), series_at(&c, 1.0, i as f64 * h).0.to_bits());
            }
        }

        #[test]
        fn mean_is_the_plain_sum_over_the_samples(x in proptest::collection::vec(-10.0f64..10.0, 1..40)) {
            // every sample count, whole blocks of 8 and partial ones; the plain serial sum
            let n = x.len();
            let mut data = vec![0.0; N_VARS * 3 * n];
            data[..n].copy_from_slice(&x);
            let st = States::from_data(data, 1.0, 0.0).unwrap();
            let want = x.iter().sum::<f64>() / n as f64;
            let scale: f64 = x.iter().map(|v| v.abs()).sum::<f64>() / n as f64;
            prop_assert!((st.mean(0) - want).abs() <= 1e-14 * scale, "{} vs {want}", st.mean(0));
        }

        #[test]
        fn extrema_match_a_search_of_the_whole_grid(c in proptest::array::uniform7(-1.0f64..1.0), flat in 0usize..5) {
            // Coefficients set to 0: flat = 1, no third harmonic; 2, only the mean (one
            // plateau); 3, a pure third harmonic; 4, a pure cos(2 w t), whose two maxima (grid
            // points 0 and 128) and two minima (64 and 192) are exactly equal on the grid.
            let mut c = c;
            match flat {
                1 => (c[3], c[6]) = (0.0, 0.0),
                2 => c[1..].fill(0.0),
                3 => (c[1], c[2], c[4], c[5]) = (0.0, 0.0, 0.0, 0.0),
                4 => {
                    let a2 = c[2];
                    c[1..].fill(0.0);
                    c[2] = a2;
                }
                _ => {}
            }
            let (hi, lo) = extrema(&c);
            for (sign, got) in [(1.0, hi), (-1.0, lo)] {
                let want = whole_grid_extremum(&c, sign);
                prop_assert_eq!((got.0.to_bits(), got.1.to_bits()), (want.0.to_bits(), want.1.to_bits()));
            }
        }
    }

    /// The extremum as first written: the grid's best point by a scan of every point (the
    /// first of the maximum), then each other local maximum, every value from `series_at`.
    fn whole_grid_extremum(c: &[f64; N_COEFFS], sign: f64) -> (f64, f64) {
        let m = EXTREMUM_GRID;
        let h = 1.0 / m as f64;
        let x: Vec<f64> = (0..m).map(|i| sign * series_at(c, 1.0, i as f64 * h).0).collect();
        let refine = |i: usize| {
            let mut s = i as f64 * h;
            for _ in 0..4 {
                let (_, d1, d2) = series_at(c, 1.0, s);
                let step = if sign * d2 < 0.0 { -d1 / d2 } else { 0.0 };
                s += step.clamp(-h, h);
            }
            let v = sign * series_at(c, 1.0, s).0;
            if v >= x[i] {
                (s, v)
            } else {
                (i as f64 * h, x[i])
            }
        };
        let top = (0..m).fold(0, |b, i| if x[i] > x[b] { i } else { b });
        let mut best = refine(top);
        for i in 0..m {
            if i != top && x[i] > x[(i + m - 1) % m] && x[i] >= x[(i + 1) % m] {
                let cand = refine(i);
                if cand.1 > best.1 {
                    best = cand;
                }
            }
        }
        (best.0, sign * best.1)
    }
}
