"""Benchmark of the thin call path (issue 21 point 4): ``mb.evaluate`` of a small wing against
the batch path's time per item.

One wing of 20 strips, 64 samples per wingstroke, the example kinematics: the time of one
``mb.evaluate`` (series, means and the Python result object), of the kernel call inside it
alone (``_core.evaluate_fourier``), and per item of ``mb.evaluate_batch`` of 64 items (the
kernel's default threads, and one thread in a subprocess); the ratio is the call path's cost
over the batch path's. The target is ``mb.evaluate`` within 3x of the batch path per item.

Each figure is the fastest of 9 rounds (the minimum is the cost on a shared machine); the
load average is printed first. Usage: ``python benches/bench_callpath.py [--rounds 9]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import mothbem as mb
from mothbem import _core
from mothbem.model.kernel import kernel_model

N_STRIPS, N_SAMPLES, BATCH = 20, 64, 64
#: Before this work (main at 6d5bffe) on this host (AMD EPYC, AVX2 only, 2 cores; quiet, load
#: 0.2): mb.evaluate 202.5 us, the batch path 18.7 us an item (2 threads), 10.8x.
BEFORE = {"evaluate_us": 202.5, "batch_us": 18.7}


def _best(f, reps: int, rounds: int) -> float:
    """Fastest mean time of ``f`` over ``rounds`` rounds of ``reps`` calls, us."""
    f()
    best = float("inf")
    for _ in range(rounds):
        t = time.perf_counter_ns()
        for _ in range(reps):
            f()
        best = min(best, (time.perf_counter_ns() - t) / reps / 1e3)
    return best


def measure(rounds: int) -> dict[str, float]:
    moth = mb.example_moth(n_strips=N_STRIPS)
    kin = mb.example_kinematics()
    _, model = kernel_model(moth, None, None, None, None)
    table = np.ascontiguousarray(kin.as_array())
    items = [kin] * BATCH
    return {
        "threads": _core.num_threads(),
        "evaluate_us": _best(lambda: mb.evaluate(moth, kin, n_samples=N_SAMPLES), 500, rounds),
        "kernel_us": _best(
            lambda: _core.evaluate_fourier(
                model, table, kin.n, kin.beta_r, 1.0, 1.0, N_SAMPLES, True
            ),
            500,
            rounds,
        ),
        "batch_us": _best(lambda: mb.evaluate_batch(moth, items, n_samples=N_SAMPLES), 20, rounds)
        / BATCH,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(measure(args.rounds)))
        return
    print(
        f"mothbem call-path benchmark: {N_STRIPS} strips x {N_SAMPLES} samples, batch of "
        f"{BATCH}; cpus {os.cpu_count()}, load average "
        f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    here = measure(args.rounds)
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--rounds", str(args.rounds)]
    one = json.loads(
        subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
    )
    e = here["evaluate_us"]
    print(f"  mb.evaluate                     {e:8.1f} us")
    print(f"    of which the kernel call      {here['kernel_us']:8.1f} us "
          f"(Python around it: {e - here['kernel_us']:.1f} us)")  # fmt: skip
    for label, r in ((f"{here['threads']} threads", here), ("1 thread", one)):
        print(
            f"  evaluate_batch per item, {label:<9} {r['batch_us']:6.1f} us: mb.evaluate is "
            f"{r['evaluate_us'] / r['batch_us']:.2f}x it   [target <= 3x]"
        )
    b = BEFORE
    print(
        f"  before (main at 6d5bffe, this host, quiet): mb.evaluate {b['evaluate_us']:.1f} us, "
        f"batch {b['batch_us']:.1f} us an item, {b['evaluate_us'] / b['batch_us']:.1f}x; "
        f"mb.evaluate now {b['evaluate_us'] / e:.2f}x faster"
    )
    print(f"load average at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
