//! The sampled kinematics at `T`: the Fourier series of the seven variables with their
//! derivatives along the directions, and the exact peak-to-peak of phi.
use super::*;
/// The Fourier series of the seven variables, sampled as [`crate::kinematics`] does, with their
/// derivatives along the directions: values in `f64`, each direction's derivative of a
/// sample from the same basis (the series are linear in their coefficients, and `n` scales
/// the first and second time derivatives by `n` and `n^2`), then seeded into `T`.
pub(super) struct Series<'a> {
    pub(super) c: Coeffs,
    pub(super) n: f64,
    pub(super) dirs: &'a [Direction],
    pub(super) table: PhaseTable,
    /// Per variable, the directions that move its coefficients (most move one variable).
    pub(super) active: [Vec<usize>; 7],
    /// The basis functions' means over the samples (the series are linear in their
    /// coefficients, so a series' mean and its derivatives are its coefficients times these).
    pub(super) mean_basis: [f64; 7],
}

impl<'a> Series<'a> {
    pub(super) fn new(c: Coeffs, n: f64, dirs: &'a [Direction], n_samples: usize) -> Self {
        let active = std::array::from_fn(|v| {
            (0..dirs.len()).filter(|&j| dirs[j].coeffs[v].iter().any(|x| *x != 0.0)).collect()
        });
        let mut s =
            Series { c, n, dirs, table: PhaseTable::new(n_samples), active, mean_basis: [0.0; 7] };
        let mut mb = [0.0; 7];
        for i in 0..n_samples {
            for (m, b) in mb.iter_mut().zip(s.basis(i)[0]) {
                *m += b;
            }
        }
        s.mean_basis = mb.map(|m| m / n_samples as f64);
        s
    }

    /// The basis of the series and of their first two time derivatives at sample `i`.
    #[inline(always)]
    fn basis(&self, i: usize) -> [[f64; 7]; 3] {
        let mut basis = [[0.0; 7]; 3];
        basis[0][0] = 1.0;
        for kk in 0..ORDER {
            let wk = 2.0 * PI * (kk + 1) as f64 * self.n;
            let (tc, ts) = (self.table.cos[kk][i], self.table.sin[kk][i]);
            basis[0][1 + kk] = tc;
            basis[0][1 + ORDER + kk] = ts;
            basis[1][1 + kk] = -wk * ts;
            basis[1][1 + ORDER + kk] = wk * tc;
            basis[2][1 + kk] = -wk * wk * tc;
            basis[2][1 + ORDER + kk] = -wk * wk * ts;
        }
        basis
    }

    /// `(x, x', x'')` of variable `v` on `basis` (of one sample).
    #[inline(always)]
    fn var<T: Real>(&self, v: usize, basis: &[[f64; 7]; 3]) -> (T, T, T) {
        let dot = |c: &[f64; 7], b: &[f64; 7]| c.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut eps = [0.0; MAX_DIRECTIONS];
        let mut out = [zero::<T>(); 3];
        for (d, b) in basis.iter().enumerate() {
            let x = dot(&self.c[v], b);
            let xn = d as f64 / self.n * x; // d x / d n: x' ~ n, x'' ~ n^2
            for (j, dir) in self.dirs.iter().enumerate() {
                eps[j] = dir.n * xn;
            }
            for &j in &self.active[v] {
                eps[j] += dot(&self.dirs[j].coeffs[v], b);
            }
            out[d] = T::seed(x, &eps[..self.dirs.len()]);
        }
        (out[0], out[1], out[2])
    }

    /// `(x, x', x'')` of variable `v` at sample `i`.
    pub(super) fn at<T: Real>(&self, v: usize, i: usize) -> (T, T, T) {
        self.var(v, &self.basis(i))
    }

    #[inline(always)]
    pub(super) fn state<T: Real>(&self, i: usize) -> State<T> {
        let b = self.basis(i);
        let (chi, dchi, ddchi) = self.var(0, &b);
        let (beta, dbeta, ddbeta) = self.var(BETA, &b);
        let (phi, dphi, ddphi) = self.var(PHI, &b);
        let (theta, dtheta, ddtheta) = self.var(3, &b);
        let (alpha, dalpha, ddalpha) = self.var(4, &b);
        let (u, _, _) = self.var(U, &b);
        let (w, _, _) = self.var(W, &b);
        State {
            chi,
            dchi,
            beta,
            dbeta,
            ddbeta,
            phi,
            dphi,
            ddphi,
            theta,
            dtheta,
            ddtheta,
            alpha,
            dalpha,
            ddalpha,
            u,
            w,
            ddchi,
            v: zero(),
            p: zero(),
            r: zero(),
            dr: zero(),
        }
    }

    /// The mean of variable `v` over the samples (as the kernel: of the samples, the same to
    /// rounding), and its derivatives: the coefficients times the basis' means.
    pub(super) fn mean<T: Real>(&self, v: usize) -> T {
        let dot = |c: &[f64; 7]| c.iter().zip(&self.mean_basis).map(|(x, y)| x * y).sum::<f64>();
        let eps: Vec<f64> = self.dirs.iter().map(|d| dot(&d.coeffs[v])).collect();
        T::seed(dot(&self.c[v]), &eps)
    }
}

/// The exact peak-to-peak of phi at `T`: its value at the extremum phases (by the envelope
/// theorem, the phases' own derivatives do not enter; `n` does not change it).
pub(super) fn phi_pp<T: Real>(series: &Series) -> T {
    let c = &series.c[PHI];
    let ((s_hi, x_hi), (s_lo, x_lo)) = extrema(c);
    let pp = x_hi - x_lo; // = peak_to_peak_exact, from the same two extrema
    if pp == 0.0 {
        return zero();
    }
    let basis = |phase: f64| -> [f64; 7] {
        let mut b = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for kk in 0..ORDER {
            let (s, co) = (2.0 * PI * (kk + 1) as f64 * phase).sin_cos();
            b[1 + kk] = co;
            b[1 + ORDER + kk] = s;
        }
        b
    };
    let (bh, bl) = (basis(s_hi), basis(s_lo));
    let eps: Vec<f64> = series
        .dirs
        .iter()
        .map(|d| (0..7).map(|j| d.coeffs[PHI][j] * (bh[j] - bl[j])).sum())
        .collect();
    T::seed(pp, &eps)
}
