//! Upper limits on the sizes the kernel accepts, checked before anything is allocated.
//!
//! The kernel's allocations scale with samples, strips and batch items; without these checks a
//! mistyped `n_samples = 10**10` asks the allocator for ~80 GB and aborts the process (an
//! allocation failure is an abort, not a panic: nothing can catch it). The limits keep every
//! allocation the kernel makes itself under about 1 GB:
//!
//! - [`MAX_SAMPLES`] samples per wingstroke: the states (168 B per sample) and the time series
//!   (about 250 B per sample) stay under 0.5 GB;
//! - [`MAX_STRIPS`] strips per wing (about 100 B of table per strip: 10 MB);
//! - [`MAX_BATCH`] items per batch (about 800 B each of parameters and results: 0.8 GB);
//! - [`MAX_STRIP_SAMPLES`] samples x strips for the per-strip forces (104 B each: 1 GB).
//!
//! The same numbers are exported to Python (`mothbem._core.MAX_SAMPLES`, ...), where
//! `mothbem.model` checks them first with messages in the user's terms.

use crate::bail;
use crate::error::ModelError;

/// Samples per wingstroke (Fourier sampling or sampled states).
pub const MAX_SAMPLES: usize = 1_000_000;
/// Blade-element strips of one wing.
pub const MAX_STRIPS: usize = 100_000;
/// Directions of one exact Jacobian (each pass of the forward mode carries 16).
pub const MAX_DIRECTIONS: usize = 256;
/// Parameter sets in one batch.
pub const MAX_BATCH: usize = 1_000_000;
/// Samples x strips of one per-strip force evaluation.
pub const MAX_STRIP_SAMPLES: usize = 10_000_000;

/// `1 <= n_samples <= MAX_SAMPLES`.
pub fn check_n_samples(n_samples: usize) -> Result<(), ModelError> {
    if n_samples == 0 {
        bail!("n_samples must be >= 1");
    }
    if n_samples > MAX_SAMPLES {
        bail!("n_samples must be <= {MAX_SAMPLES}, got {n_samples}");
    }
    Ok(())
}

/// `n_strips <= MAX_STRIPS` (an empty wing is refused by the strip table itself).
pub fn check_n_strips(n_strips: usize) -> Result<(), ModelError> {
    if n_strips > MAX_STRIPS {
        bail!("the wing has {n_strips} strips; at most {MAX_STRIPS} are allowed (n_strips)");
    }
    Ok(())
}

/// Samples of all items of one batch of sampled states together (168 B each: about 1 GB).
pub const MAX_BATCH_SAMPLES: usize = 6_000_000;
/// Terms of one term decomposition (`model::N_TERMS`), for the size of its arrays.
pub const TERMS: usize = 16;

// The limits bound the allocations to about a gigabyte, checked when the crate compiles.
// States: 7 variables x 3 derivatives x 8 B per sample.
const _: () = assert!(MAX_SAMPLES * 7 * 3 * 8 <= 200_000_000);
// Per-strip forces: 4 vectors of 3 plus alpha_e, 8 B each.
const _: () = assert!(MAX_STRIP_SAMPLES * 13 * 8 <= 1_100_000_000);
// Term forces: TERMS x (force + moment) x 3 x 8 B per sample.
const _: () = assert!(TERMS == crate::model::N_TERMS);
const _: () = assert!(MAX_SAMPLES * TERMS * 6 * 8 <= 800_000_000);
// Batches of sampled states: 7 x 3 x 8 B per sample, copied once.
const _: () = assert!(MAX_BATCH_SAMPLES * 7 * 3 * 8 <= 1_100_000_000);

/// `n_samples <= MAX_SAMPLES` for the term forces: `TERMS` forces and moments of 3 values per
/// sample (768 B per sample: at most about 0.8 GB).
pub fn check_term_samples(n_samples: usize) -> Result<(), ModelError> {
    check_n_samples(n_samples)
}

/// The samples of a batch of sampled states, in total, `<= MAX_BATCH_SAMPLES`.
pub fn check_batch_samples(total: usize) -> Result<(), ModelError> {
    if total > MAX_BATCH_SAMPLES {
        bail!("the batch's sampled states have {total} samples in all; at most {MAX_BATCH_SAMPLES} are allowed (split the batch)");
    }
    Ok(())
}

/// `1 <= batch <= MAX_BATCH`.
pub fn check_batch(size: usize) -> Result<(), ModelError> {
    if size == 0 {
        bail!("the batch is empty");
    }
    if size > MAX_BATCH {
        bail!("the batch has {size} items; at most {MAX_BATCH} are allowed (batch size)");
    }
    Ok(())
}

/// `n_samples x n_strips <= MAX_STRIP_SAMPLES` (per-strip forces keep every sample of every strip).
pub fn check_strip_samples(n_samples: usize, n_strips: usize) -> Result<(), ModelError> {
    let total = n_samples.saturating_mul(n_strips);
    if total > MAX_STRIP_SAMPLES {
        bail!(
            "per-strip forces for n_samples={n_samples} x n_strips={n_strips} = {total} strip-samples; \
             at most {MAX_STRIP_SAMPLES} are allowed (lower n_samples)"
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_inclusive_and_named() {
        assert!(check_n_samples(1).is_ok());
        assert!(check_n_samples(1_000_000).is_ok());
        assert_eq!(check_n_samples(0).unwrap_err().0, "n_samples must be >= 1");
        assert_eq!(
            check_n_samples(1_000_001).unwrap_err().0,
            "n_samples must be <= 1000000, got 1000001"
        );
        assert!(check_n_samples(usize::MAX)
            .unwrap_err()
            .0
            .contains("n_samples must be <= 1000000"));
        assert!(check_n_strips(100_000).is_ok());
        assert!(check_n_strips(100_001).unwrap_err().0.contains("100001 strips; at most 100000"));
        assert!(check_batch(1_000_000).is_ok());
        assert_eq!(check_batch(0).unwrap_err().0, "the batch is empty");
        assert!(check_batch(1_000_001).unwrap_err().0.contains("1000001 items; at most 1000000"));
        // 10^7 exactly is allowed; one more strip-sample is not; no overflow at usize::MAX.
        assert!(check_strip_samples(100_000, 100).is_ok());
        assert!(check_strip_samples(100_001, 100)
            .unwrap_err()
            .0
            .contains("= 10000100 strip-samples"));
        assert!(check_strip_samples(usize::MAX, usize::MAX).is_err());
    }
}

#[cfg(test)]
mod model_tests {
    //! Every sized entry point refuses an oversized input with a named error, before allocating.
    use super::*;
    use crate::batch::{evaluate_batch, Params};
    use crate::kinematics::{try_sample_fourier, Coeffs, States, N_VARS};
    use crate::model::{strip_series, BodyParams, Constants, Moth, Options};
    use crate::strips::StripTable;

    fn moth(n: usize) -> Result<Moth, ModelError> {
        let dr = 0.05 / n as f64;
        let r: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dr).collect();
        let tab = StripTable::new(&r, &vec![0.01; n], &vec![0.0025; n], &vec![dr; n])?;
        Moth::new(
            tab,
            BodyParams { mass: 1e-3, wing_mass: 2e-5, length: 0.04, hinge_x: 0.0, hinge_z: 0.0 },
        )
    }

    fn coeffs() -> Coeffs {
        let mut c = [[0.0; 7]; N_VARS];
        c[2][1] = 1.0; // phi = cos(2 pi n t)
        c[4][0] = 1.2; // alpha
        c
    }

    #[test]
    fn strips_above_the_limit_are_refused() {
        assert!(moth(MAX_STRIPS).is_ok());
        let e = moth(MAX_STRIPS + 1).unwrap_err().0;
        assert_eq!(e, "the wing has 100001 strips; at most 100000 are allowed (n_strips)");
    }

    #[test]
    fn samples_above_the_limit_are_refused_before_allocating() {
        // 2^63 samples would overflow the allocation size; 10^10 would ask for 80 GB.
        for n in [MAX_SAMPLES + 1, 10_000_000_000, 1usize << 63, usize::MAX] {
            let e = try_sample_fourier(&coeffs(), 25.0, 0.0, n).unwrap_err().0;
            assert_eq!(e, format!("n_samples must be <= 1000000, got {n}"));
        }
        assert_eq!(
            try_sample_fourier(&coeffs(), 25.0, 0.0, 0).unwrap_err().0,
            "n_samples must be >= 1"
        );
        assert_eq!(try_sample_fourier(&coeffs(), 25.0, 0.0, 4).unwrap().data.len(), 7 * 3 * 4);
        let m = moth(4).unwrap();
        let p = Params { coeffs: coeffs(), n: 25.0, beta_r: 0.0, k_l: 1.0, k_d: 1.0 };
        let e = evaluate_batch(
            &m,
            &[p],
            1usize << 63,
            &Constants::default(),
            &Options::default(),
            true,
        )
        .unwrap_err()
        .0;
        assert_eq!(e, format!("n_samples must be <= 1000000, got {}", 1usize << 63));
        let e = evaluate_batch(&m, &[], 16, &Constants::default(), &Options::default(), true)
            .unwrap_err()
            .0;
        assert_eq!(e, "the batch is empty");
        let e = States::from_data(vec![0.0; 7 * 3 * (MAX_SAMPLES + 1)], 0.04, 0.0).unwrap_err().0;
        assert_eq!(e, "n_samples must be <= 1000000, got 1000001");
    }

    #[test]
    fn per_strip_forces_bound_samples_times_strips() {
        let m = moth(100).unwrap();
        let st = try_sample_fourier(&coeffs(), 25.0, 0.0, 100_001).unwrap();
        let e = strip_series(&m, &st, 1.0, 1.0, &Constants::default(), &Options::default())
            .unwrap_err()
            .0;
        assert!(e.contains("n_samples=100001 x n_strips=100 = 10000100 strip-samples"), "{e}");
        let st = try_sample_fourier(&coeffs(), 25.0, 0.0, 8).unwrap();
        let out =
            strip_series(&m, &st, 1.0, 1.0, &Constants::default(), &Options::default()).unwrap();
        assert_eq!(out.lift.len(), 8 * 100 * 3);
    }
}
