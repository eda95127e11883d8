//! Times the exact Jacobian of the wingstroke means against the finite differences it replaces:
//! `cargo bench --bench jacobian_timing` (`NSTRIPS`, `NSAMPLES`, `NDIRS`, `RAYON_NUM_THREADS`
//! to change the sizes and threads).
//!
//! Prints, for 200 strips and 512 samples (the trim's defaults) and the trim's 12 default
//! directions: one forces-only evaluation, a forward-difference Jacobian (one batch of
//! `NDIRS` evaluations, as the trim's least squares makes it), and the exact Jacobian with
//! and without power. Best of 7 runs: the machine is shared, the minimum is the cost.
use mothbem::batch::{evaluate_batch, Params};
use mothbem::model::{Constants, Options};
use mothbem::tangent::{jacobian, Direction, Point};
use std::time::Instant;

mod common;
use common::{coeffs, moth};

fn env(name: &str, default: usize) -> usize {
    std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn best_of(reps: usize, mut f: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..reps {
            acc += f();
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    assert!(acc.is_finite());
    best
}

fn main() {
    let (n, ns, nd) = (env("NSTRIPS", 200), env("NSAMPLES", 512), env("NDIRS", 12));
    let moth = moth(n);
    let coeffs = coeffs();
    let (c0, o) = (Constants::default(), Options::default());
    let pt = Point { coeffs, n: 26.1, beta_r: 0.0, k_l: 1.0, k_d: 1.0, body: Default::default() };
    // The trim's unknowns: n, beta_r, the means of chi and beta, the means and p-p scales of
    // phi, alpha and theta, k_L, k_D (repeated cyclically past 12).
    let dirs: Vec<Direction> = (0..nd)
        .map(|j| {
            let mut d = Direction::default();
            match j % 12 {
                0 => d.n = 1.0,
                1 => d.beta_r = 1.0,
                2 => d.coeffs[0][0] = 1.0,
                3 => d.coeffs[1][0] = 1.0,
                4 | 6 | 8 => d.coeffs[2 + (j % 12 - 4) / 2][0] = 1.0,
                5 | 7 | 9 => {
                    let v = 2 + (j % 12 - 5) / 2;
                    d.coeffs[v][1..].copy_from_slice(&coeffs[v][1..]);
                }
                10 => d.k_l = 1.0,
                _ => d.k_d = 1.0,
            }
            d
        })
        .collect();
    let eval = || {
        evaluate_batch(
            &moth,
            &[Params { coeffs, n: pt.n, beta_r: 0.0, k_l: 1.0, k_d: 1.0 }],
            ns,
            &c0,
            &o,
            false,
        )
        .unwrap()[0]
            .force()
            .z
    };
    let items: Vec<Params> = (0..nd)
        .map(|j| Params {
            coeffs,
            n: pt.n * (1.0 + 1e-6 * j as f64),
            beta_r: 0.0,
            k_l: 1.0,
            k_d: 1.0,
        })
        .collect();
    let fd = || evaluate_batch(&moth, &items, ns, &c0, &o, false).unwrap()[0].force().z;
    if std::env::var("ONLY").is_ok_and(|v| v == "exact") {
        // for `perf stat`: the exact Jacobian alone, 50 times
        let acc: f64 = (0..50)
            .map(|_| jacobian(&moth, &pt, &dirs, ns, &c0, &o, false, true).unwrap().d[0][2])
            .sum();
        println!("{acc:e}");
        return;
    }
    let threads = rayon::current_num_threads();
    println!("{n} strips x {ns} samples, {nd} directions, {threads} thread(s)");
    let t1 = best_of(20, eval);
    println!("one evaluation, forces only:           {:.3} ms", t1 * 1e3);
    let tf = best_of(5, fd);
    println!(
        "forward differences ({nd} evaluations): {:.3} ms ({:.1} evaluations)",
        tf * 1e3,
        tf / t1
    );
    for power in [false, true] {
        let te =
            best_of(5, || jacobian(&moth, &pt, &dirs, ns, &c0, &o, power, true).unwrap().d[0][2]);
        println!("exact Jacobian, with_power={power:<5}:   {:.3} ms ({:.1} evaluations; {:.2}x faster than the differences)", te * 1e3, te / t1, tf / te);
    }
}
