//! Times one evaluation of the kernel (means only), single thread: `cargo bench --bench kernel_timing` (NSTRIPS=... to change the strip count).
use mothbem::kinematics::sample_fourier;
use mothbem::model::{run, BodyParams, Constants, Moth, Options};
use mothbem::strips::StripTable;
use std::time::Instant;

fn main() {
    let n: usize = std::env::var("NSTRIPS").ok().and_then(|s| s.parse().ok()).unwrap_or(200);
    let big_r = 0.0483;
    let dr = big_r / n as f64;
    let r: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dr).collect();
    let c: Vec<f64> = r.iter().map(|&x| { let s = x / big_r; 0.03 * s.powf(0.7) * (1.0 - s).powf(0.45) }).collect();
    let e: Vec<f64> = c.iter().map(|c| c / 4.0).collect();
    let drs = vec![dr; n];
    let moth = Moth::new(StripTable::new(&r, &c, &e, &drs).unwrap(),
        BodyParams { mass: 1.57e-3, wing_mass: 4e-5, length: 0.0455, hinge_x: 0.005, hinge_z: -0.003 }).unwrap();
    let mut coeffs = [[0.0; 7]; 7];
    coeffs[0] = [0.60, -0.0025, 0.0027, -0.0007, -0.0194, -0.0037, -0.0025];
    coeffs[1] = [0.4741, 0.0021, -0.0033, 0.0007, 0.0211, 0.0037, 0.0030];
    coeffs[2] = [0.3343, 0.9570, 0.0412, 0.0174, 0.0512, -0.0815, 0.0];
    coeffs[3] = [0.0016, 0.0050, -0.0404, -0.0215, -0.0735, -0.0109, 0.0121];
    coeffs[4] = [1.4739, -0.0141, -0.1376, -0.0183, -0.6555, -0.0785, -0.0404];
    coeffs[5] = [1.7426, 0.0260, 0.0085, 0.0131, -0.0367, 0.0108, 0.0121];
    coeffs[6] = [-0.2398, 0.1273, -0.0181, 0.0037, 0.0092, 0.0298, 0.0039];
    let st = sample_fourier(&coeffs, 26.1, 0.0, 256);
    let c0 = Constants::default();
    let o = Options::default();
    for with_power in [false, true] {
        // best of 7 runs of 300 evaluations: the machine is shared, the minimum is the cost.
        let reps = 300;
        let mut best = f64::INFINITY;
        let mut acc = 0.0;
        for _ in 0..7 {
            let t = Instant::now();
            for _ in 0..reps {
                acc += run(&moth, &st, 1.0, 1.0, &c0, &o, with_power, |_, _| {}).unwrap().force().z;
            }
            best = best.min(t.elapsed().as_secs_f64() / reps as f64);
        }
        println!("with_power={with_power}: {:.3} ms per evaluation, {:.2} ns per strip-sample ({acc:.3e})", best * 1e3, best / (256.0 * n as f64) * 1e9);
    }
}
