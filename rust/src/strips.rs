//! The blade-element strip table (docs/model.md section 3), as a structure of arrays.
//!
//! Per-strip factors that do not change during a wingstroke are precomputed once, and the
//! arrays are padded with zero-chord strips to a multiple of [`LANES`] so the inner loop over
//! strips vectorises. Added mass and inertia depend on the strips only through a few moments,
//! precomputed here too.

use crate::bail;
use crate::error::{check_finite, ModelError};
use std::f64::consts::PI;

/// Strips processed together in the inner loop (AVX2: 4 doubles; the arrays are padded to a
/// multiple of 8 for the AVX-512 loop).
pub const LANES: usize = 4;
/// Padding of the strip arrays.
pub const PAD: usize = 8;

#[derive(Debug, Clone)]
pub struct StripTable {
    /// Real strips.
    pub n_strips: usize,
    /// Padded length (multiple of LANES).
    pub n_padded: usize,
    /// Strip radius r, m.
    pub r: Vec<f64>,
    /// `c dr`, m^2.
    pub c_dr: Vec<f64>,
    /// `C_R c^2 dr = pi (0.75 c - e) c dr`, m^3 (rotational force, SI [13]).
    pub crot_dr: Vec<f64>,
    /// Quarter-chord line from the axis, `d = e - c/4`, m.
    pub d: Vec<f64>,
    /// Half-chord line from the axis, `h = e - c/2`, m.
    pub h: Vec<f64>,
    /// Added-mass factors per strip, `c^2 dr` (m^3) and `c^3/4 dr` (m^4).
    pub c2_dr: Vec<f64>,
    pub c3_dr: Vec<f64>,
    /// Wing area S = sum c dr, m^2.
    pub area: f64,
    /// Wing length R, m.
    pub length: f64,
    /// Radius of the second moment of area, m.
    pub r2: f64,
    /// Moments for the added mass (all `sum(... dr)`): r c^2, r^2 c^2, h c^2, h r c^2, h^2 c^2,
    /// and for the printed form c^3/4, r c^3/4, h c^3/4.
    pub am: AddedMassMoments,
    /// First and second moments of area, `sum c r dr`, `sum c r^2 dr`.
    pub s1: f64,
    pub s2: f64,
    /// Padded geometric columns for the strip sums.
    pub geo: Geometry,
    /// Rotational damping (Whitney & Wood 2010) per strip, `dr` times the chordwise integral
    /// `I2 = int |x| x dx` over the chord, `x` from the pitching axis toward the leading edge
    /// (from `e - c` to `e`), m^4.
    pub rd_dr: Vec<f64>,
    /// Its sums `[sum I2 dr, sum r I2 dr, sum I3 dr]`, `I3 = int |x| x^2 dx` (the chordwise
    /// moment arm of the damping force).
    pub rdamp: [f64; 3],
}

/// `int_{e-c}^{e} |x| x dx` and `int_{e-c}^{e} |x| x^2 dx`: the chordwise integrals of the
/// rotational damping, for a chord `c` with its leading edge `e` ahead of the axis.
pub fn damping_integrals(c: f64, e: f64) -> (f64, f64) {
    let t = e - c;
    ((e.abs() * e * e - t.abs() * t * t) / 3.0, (e.abs() * e * e * e - t.abs() * t * t * t) / 4.0)
}

/// Per-strip geometric columns the strip sums weight by: 1, r^2, r d; and the same weights
/// times `c dr` or `C_R c^2 dr`, so that the strip loops ([`crate::aero::strip_sums_lanes`],
/// [`crate::aero::strip_sums_fused`]) take each sum as one product per strip (`w_*`: `c dr` times r, d, r^2, r d; `wr_*`:
/// `C_R c^2 dr` times r, h).
#[derive(Debug, Clone)]
pub struct Geometry {
    pub one: Vec<f64>,
    pub r2: Vec<f64>,
    pub rd: Vec<f64>,
    pub w_r: Vec<f64>,
    pub w_d: Vec<f64>,
    pub w_r2: Vec<f64>,
    pub w_rd: Vec<f64>,
    pub wr_r: Vec<f64>,
    pub wr_h: Vec<f64>,
}

#[derive(Debug, Clone, Copy, Default)]
pub struct AddedMassMoments {
    pub rc2: f64,
    pub r2c2: f64,
    pub hc2: f64,
    pub hrc2: f64,
    pub h2c2: f64,
    pub c3: f64,
    pub rc3: f64,
    pub hc3: f64,
}

impl StripTable {
    /// Build from strip radii `r`, chords `c`, LE-to-axis distances `e` and widths `dr` (m).
    pub fn new(r: &[f64], c: &[f64], e: &[f64], dr: &[f64]) -> Result<Self, ModelError> {
        let n = r.len();
        if n == 0 {
            bail!("the wing has no strips");
        }
        for (name, x) in [("c", c), ("e", e), ("dr", dr)] {
            if x.len() != n {
                bail!("{name} has {} strips but r has {n}", x.len());
            }
        }
        for (name, x) in [("r", r), ("c", c), ("e", e), ("dr", dr)] {
            check_finite(name, x)?;
        }
        if let Some(i) = c.iter().position(|&x| x < 0.0) {
            bail!("c must be >= 0; entry {i} is {}", c[i]);
        }
        if let Some(i) = dr.iter().position(|&x| !(x > 0.0)) {
            bail!("dr must be > 0; entry {i} is {}", dr[i]);
        }
        if let Some(i) = r.iter().position(|&x| !(x > 0.0)) {
            bail!("r must be > 0; entry {i} is {}", r[i]);
        }
        let area: f64 = c.iter().zip(dr).map(|(c, d)| c * d).sum();
        if !(area > 0.0) {
            bail!("wing area must be > 0, got {area}");
        }
        let np = n.div_ceil(PAD) * PAD;
        let pad = |v: Vec<f64>| -> Vec<f64> {
            let mut v = v;
            v.resize(np, 0.0);
            v
        };
        let it = || (0..n).map(|i| (r[i], c[i], e[i], dr[i]));
        let mut am = AddedMassMoments::default();
        let (mut s1, mut s2) = (0.0, 0.0);
        for (r, c, e, dr) in it() {
            let h = e - c / 2.0;
            let c2 = c * c * dr;
            let c3 = c * c * c / 4.0 * dr;
            am.rc2 += r * c2;
            am.r2c2 += r * r * c2;
            am.hc2 += h * c2;
            am.hrc2 += h * r * c2;
            am.h2c2 += h * h * c2;
            am.c3 += c3;
            am.rc3 += r * c3;
            am.hc3 += h * c3;
            s1 += c * r * dr;
            s2 += c * r * r * dr;
        }
        let mut rdamp = [0.0; 3];
        for (r, c, e, dr) in it() {
            let (i2, i3) = damping_integrals(c, e);
            rdamp[0] += i2 * dr;
            rdamp[1] += r * i2 * dr;
            rdamp[2] += i3 * dr;
        }
        let geo = Geometry {
            one: pad(vec![1.0; n]),
            r2: pad(r.iter().map(|r| r * r).collect()),
            rd: pad(it().map(|(r, c, e, _)| r * (e - c / 4.0)).collect()),
            w_r: pad(it().map(|(r, c, _, dr)| c * dr * r).collect()),
            w_d: pad(it().map(|(_, c, e, dr)| c * dr * (e - c / 4.0)).collect()),
            w_r2: pad(it().map(|(r, c, _, dr)| c * dr * (r * r)).collect()),
            w_rd: pad(it().map(|(r, c, e, dr)| c * dr * (r * (e - c / 4.0))).collect()),
            wr_r: pad(it().map(|(r, c, e, dr)| PI * (0.75 * c - e) * c * dr * r).collect()),
            wr_h: pad(it()
                .map(|(_, c, e, dr)| PI * (0.75 * c - e) * c * dr * (e - c / 2.0))
                .collect()),
        };
        Ok(StripTable {
            geo,
            n_strips: n,
            n_padded: np,
            r: pad(r.to_vec()),
            c_dr: pad(it().map(|(_, c, _, dr)| c * dr).collect()),
            crot_dr: pad(it().map(|(_, c, e, dr)| PI * (0.75 * c - e) * c * dr).collect()),
            d: pad(it().map(|(_, c, e, _)| e - c / 4.0).collect()),
            h: pad(it().map(|(_, c, e, _)| e - c / 2.0).collect()),
            c2_dr: pad(it().map(|(_, c, _, dr)| c * c * dr).collect()),
            c3_dr: pad(it().map(|(_, c, _, dr)| c * c * c / 4.0 * dr).collect()),
            rd_dr: pad(it().map(|(_, c, e, dr)| damping_integrals(c, e).0 * dr).collect()),
            rdamp,
            area,
            length: r[n - 1] + dr[n - 1] / 2.0,
            r2: (s2 / area).sqrt(),
            am,
            s1,
            s2,
        })
    }

    /// Mean chord S / R, m.
    pub fn mean_chord(&self) -> f64 {
        self.area / self.length
    }
}
