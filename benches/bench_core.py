"""Performance benchmark of the mothbem core (issue 2, "Performance").

Run ``python benches/bench_core.py`` (``--quick`` for a short smoke run). It prints, in one run:

(a) one evaluation at 200 strips and the default N (``mb.DEFAULT_N_SAMPLES``), single thread:
    the public ``mb.evaluate`` (time series and means; it never uses more than one thread) and,
    for the kernel alone, the per-item cost of a one-thread batch (means only);
(b) a batch of 10,000 evaluations (``mb.evaluate_batch``, means, ``with_power`` True and False)
    on 1 thread and on all threads, with the speed-up;
(c) the same single evaluation in the plain numpy implementation ``benches/numpy_model.py``, the
    ratio numpy / Rust, and the agreement of the two;
(d) the kernel's all-in cost per strip-sample at 200 strips x 256 samples through the batch path
    (one item of a 1-thread ``mb.evaluate_batch`` with power: Fourier sampling and the exact
    phi p-p included; best of several runs), and numpy at the same size, from the same run.
    ``cargo bench --bench kernel_timing`` prints the kernel's own breakdown (linear-cost table
    and fit, strip loop alone, thread scaling).

Rayon sizes its pool from ``RAYON_NUM_THREADS`` at first use, so each timing runs in its own
subprocess of this script with that variable set (and the BLAS thread variables at 1, so numpy
runs on one thread too). Times are medians of several repeats; the load average is printed before
and after, since other work on the machine inflates them.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
BATCH = 10_000
TARGET_NS = 4.0  # ns per strip-sample, one evaluation
TARGET_NUMPY = 50.0  # numpy / Rust
TARGET_SPEEDUP = 1.9  # batch, 1 -> 2 threads
TARGET_ALL_IN_NS = 2.0  # ns per strip-sample, 200 x 256, batch path, 1 thread, with power
N_ALL_IN = 256


# ---------------------------------------------------------------------------------------------
# workers (run in subprocesses)
# ---------------------------------------------------------------------------------------------
def _median_time(fn, number: int, repeat: int, warm=None) -> float:
    """Median over ``repeat`` runs of the mean time of ``number`` calls, s."""
    (warm or fn)()  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    times.sort()
    return times[len(times) // 2]


def _batch_inputs(size: int):
    """``size`` distinct trim-like parameter sets around the example kinematics (fixed seed)."""
    import numpy as np

    import mothbem as mb

    kin = mb.example_kinematics()
    rng = np.random.default_rng(2021)
    table = np.repeat(kin.as_array()[None], size, axis=0).copy()
    # perturb the means of chi, beta, phi, theta, alpha by up to +-3 deg, scale phi's amplitude
    table[:, :5, 0] += np.radians(rng.uniform(-3.0, 3.0, (size, 5)))
    table[:, 2, 1:] *= rng.uniform(0.9, 1.1, (size, 1))
    n = kin.n * rng.uniform(0.95, 1.05, size)
    beta_r = np.radians(rng.uniform(-2.0, 2.0, size))
    k_L = rng.uniform(0.6, 1.4, size)
    k_D = rng.uniform(0.5, 2.0, size)
    return table, n, beta_r, k_L, k_D


def worker(kind: str, quick: bool) -> dict:
    import mothbem as mb

    moth, kin = mb.example_moth(), mb.example_kinematics()
    N = mb.DEFAULT_N_SAMPLES
    ns = moth.wing.n_strips
    out: dict = {"threads": mb._core.num_threads(), "N": N, "n_strips": ns}
    if kind == "single":
        out["evaluate"] = _median_time(
            lambda: mb.evaluate(moth, kin), 20 if quick else 200, 3 if quick else 9
        )
    elif kind == "numpy":
        sys.path.insert(0, str(HERE))
        from numpy_model import numpy_evaluate

        out["numpy"] = _median_time(
            lambda: numpy_evaluate(moth, kin, n_samples=N), 2 if quick else 5, 3 if quick else 7
        )
        out["numpy_256"] = _median_time(
            lambda: numpy_evaluate(moth, kin, n_samples=N_ALL_IN),
            2 if quick else 5,
            3 if quick else 7,
        )
    elif kind == "all_in":
        # best of many short 1-thread batches at N = 256: the minimum is the cost on a shared
        # machine
        size = 40
        table, n, beta_r, k_L, k_D = _batch_inputs(size)
        out["size"] = size

        def g():
            return mb.evaluate_batch(
                moth, coeffs=table, n=n, beta_r=beta_r, k_L=k_L, k_D=k_D, n_samples=N_ALL_IN
            )

        g()
        best = float("inf")
        for _ in range(5 if quick else 40):
            t0 = time.perf_counter()
            g()
            best = min(best, time.perf_counter() - t0)
        out["all_in"] = best / size
    elif kind == "batch":
        size = 500 if quick else BATCH
        table, n, beta_r, k_L, k_D = _batch_inputs(size)
        out["size"] = size
        for wp in (True, False):

            def f(m=size):
                return mb.evaluate_batch(
                    moth,
                    coeffs=table[:m],
                    n=n[:m],
                    beta_r=beta_r[:m],
                    k_L=k_L[:m],
                    k_D=k_D[:m],
                    with_power=wp,
                )

            out[f"with_power={wp}"] = _median_time(f, 1, 3, warm=lambda: f(200))
    else:
        raise SystemExit(f"unknown worker {kind!r}")
    return out


def run_worker(kind: str, threads: int, quick: bool) -> dict:
    env = dict(
        os.environ,
        RAYON_NUM_THREADS=str(threads),
        OMP_NUM_THREADS="1",
        OPENBLAS_NUM_THREADS="1",
        MKL_NUM_THREADS="1",
    )
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", kind]
    if quick:
        cmd.append("--quick")
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


# ---------------------------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------------------------
def machine() -> list[str]:
    import numpy as np

    import mothbem as mb

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return [
        f"CPU: {cpu}; {os.cpu_count()} logical cores (affinity: "
        f"{len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else '?'})",
        f"Python {platform.python_version()} ({platform.machine()}), numpy {np.__version__}, "
        f"mothbem {mb.__version__}",
        f"load average (1, 5, 15 min): {', '.join(f'{x:.2f}' for x in os.getloadavg())}",
    ]


def agreement() -> list[str]:
    import numpy as np

    import mothbem as mb

    sys.path.insert(0, str(HERE))
    from numpy_model import numpy_evaluate

    moth, kin = mb.example_moth(), mb.example_kinematics()
    N = mb.DEFAULT_N_SAMPLES
    ref = mb.evaluate(moth, kin, n_samples=N)
    lines = []
    for mode in ("exact",):
        o = numpy_evaluate(moth, kin, n_samples=N, phi_pp=mode)

        def rel(a, b):
            a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
            return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))

        lines.append(
            f"  phi_pp {mode:7s}: mean force {rel(o['force_mean'], ref.force_mean):.1e}, "
            f"mean moment {rel(o['moment_mean'], ref.moment_mean):.1e}, "
            f"mean |P_inr| {rel(o['mean_abs_inertial_power'], ref.mean_abs_inertial_power):.1e}, "
            f"P_aer {rel(o['power']['total'], ref.power.total):.1e} "
            f"(P_ind {rel(o['power']['induced'], ref.power.induced):.1e}, "
            f"P_pro {rel(o['power']['profile'], ref.power.profile):.1e}, "
            f"P_par {rel(o['power']['parasite'], ref.power.parasite):.1e})"
        )
    return lines


def main(quick: bool) -> None:
    ncpu = os.cpu_count() or 1
    print("mothbem core benchmark" + (" (QUICK: not for the record)" if quick else ""))
    load0 = os.getloadavg()[0]
    for line in machine():
        print("  " + line)
    single = run_worker("single", 1, quick)
    npy = run_worker("numpy", 1, quick)
    # 1- and all-thread batches in alternating processes, the fastest of each kept (the
    # minimum is the cost on a shared machine; drift falls on both)
    rounds = [(run_worker("batch", 1, quick), run_worker("batch", ncpu, quick)) for _ in range(3)]
    b1 = {k: min(r[0][k] for r in rounds) for k in rounds[0][0]}
    bn = {k: min(r[1][k] for r in rounds) for k in rounds[0][1]}
    ai = run_worker("all_in", 1, quick)
    N, ns = single["N"], single["n_strips"]
    cells = N * ns
    size = b1["size"]
    print(
        f"\nexample moth, example kinematics: {ns} strips x N = {N} samples = {cells} strip-samples"
    )

    print("\n(a) one evaluation, single thread")
    t = single["evaluate"]
    print(
        f"  mb.evaluate (series + means, Python call): {t * 1e3:8.3f} ms  "
        f"{t / cells * 1e9:6.2f} ns/strip-sample   [target <= {TARGET_NS:g} ns]"
    )
    for wp in (True, False):
        tk = b1[f"with_power={wp}"] / size
        print(
            f"  kernel, per item of a 1-thread batch, with_power={wp!s:5s}: {tk * 1e3:8.3f} ms  "
            f"{tk / cells * 1e9:6.2f} ns/strip-sample"
        )

    print(
        f"\n(b) batch of {size} evaluations (mb.evaluate_batch, means; the fastest of 3 "
        "alternating rounds, each the median of 3 runs)"
    )
    all_label = f"{bn['threads']} threads"
    print(f"  {'':18s}{'1 thread':>12s}{all_label:>12s}{'speed-up':>10s}")
    for wp in (True, False):
        k = f"with_power={wp}"
        print(
            f"  with_power={wp!s:5s}  {b1[k]:10.3f} s{bn[k]:10.3f} s{b1[k] / bn[k]:9.2f}x"
            f"   [target >= {TARGET_SPEEDUP:g}x on 2 threads]"
        )
    print(f"  (rayon pools: {b1['threads']} and {bn['threads']} threads)")
    for wp in (True, False):
        k = f"with_power={wp}"
        each = ", ".join(f"{r[0][k] / r[1][k]:.2f}x" for r in rounds)
        print(f"  with_power={wp!s:5s} round by round: {each}")

    print("\n(c) the same single evaluation in numpy (benches/numpy_model.py), single thread")
    tn = npy["numpy"]
    tk = b1["with_power=True"] / size
    print(f"  numpy_evaluate: {tn * 1e3:8.3f} ms  {tn / cells * 1e9:7.1f} ns/strip-sample")
    print(f"  ratio numpy / mb.evaluate:          {tn / t:6.1f}x   [target >= {TARGET_NUMPY:g}x]")
    print(f"  ratio numpy / kernel (batch item):  {tn / tk:6.1f}x")
    print(f"\n  agreement with mb.evaluate at N = {N} (max relative difference):")
    for line in agreement():
        print(line)
    print(
        "  (phi_pp in the induced speed: the series' exact max - min on both sides, docs/model.md "
        "section 2)"
    )
    print(
        f"\n(d) all-in at {ns} strips x N = {N_ALL_IN}, batch path (1-thread mb.evaluate_batch, "
        "with power, Fourier sampling included), best of several runs"
    )
    ta, t256 = ai["all_in"], npy["numpy_256"]
    cells256 = ns * N_ALL_IN
    print(
        f"  kernel: {ta * 1e6:8.1f} us per evaluation  {ta / cells256 * 1e9:6.2f} ns/strip-sample"
        f"   [target <= {TARGET_ALL_IN_NS:g} ns]"
    )
    print(
        f"  numpy_evaluate at N = {N_ALL_IN}: {t256 * 1e3:8.3f} ms  "
        f"(numpy / kernel {t256 / ta:6.0f}x)"
    )
    load = os.getloadavg()
    print(
        f"\n  load average after: {', '.join(f'{x:.2f}' for x in load)} "
        "(includes this benchmark's own 2-thread runs)"
    )
    if load0 > 0.5:
        print(
            "  WARNING: the machine was busy at the start (load > 0.5): timings and the thread "
            "speed-up are pessimistic"
        )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="short smoke run (not for the record)")
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker, args.quick)))
    else:
        main(args.quick)
