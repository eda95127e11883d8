"""Benchmark of the thin call path (issue 21 point 4): ``mb.evaluate`` of a small wing against
the batch path's time per item.

One wing of 20 strips, 64 samples per wingstroke, the example kinematics: the time of one
``mb.evaluate`` (series, means and the Python result object), of the kernel call inside it
alone (``_core.evaluate_fourier``), and per item of ``mb.evaluate_batch`` of 64 items (the
kernel's default threads, and one thread in a subprocess); the ratio is the call path's cost
over the batch path's. The target is ``mb.evaluate`` within 3x of the batch path per item.

Each figure is the fastest of many short rounds (the minimum is the cost on a shared machine),
each configuration in its own process, alternating, three times; the load average is printed
first. With ``--before DIR`` (the ``python`` directory of a checkout of main at 6d5bffe, with
its compiled kernel) the same is measured for the code before this work, in the same run.
Usage: ``python benches/bench_callpath.py [--rounds 40] [--before DIR]``.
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

N_STRIPS, N_SAMPLES, BATCH = 20, 64, 64
#: Before this work (main at 6d5bffe) on this host (AMD EPYC, AVX2 only, 2 cores), measured as
#: here with ``--before`` on 2026-12-24 (load average 3.6: other builds running): mb.evaluate
#: 107.2 us (the kernel call 34.6 us), the batch path 20.7 us an item (2 threads), 5.18x.
BEFORE = {"evaluate_us": 107.2, "batch_us": 20.7}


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
    try:
        from mothbem.model.kernel import kernel_model
    except ImportError:  # before the split of mothbem.model.evaluation
        from mothbem.model.evaluation import _kernel_model as kernel_model  # type: ignore

    moth = mb.example_moth(n_strips=N_STRIPS)
    kin = mb.example_kinematics()
    _, model = kernel_model(moth, None, None, None, None)
    table = np.ascontiguousarray(kin.as_array())
    items = [kin] * BATCH
    return {
        "threads": _core.num_threads(),
        "evaluate_us": _best(lambda: mb.evaluate(moth, kin, n_samples=N_SAMPLES), 100, rounds),
        "kernel_us": _best(
            lambda: _core.evaluate_fourier(
                model, table, kin.n, kin.beta_r, 1.0, 1.0, N_SAMPLES, True
            ),
            100,
            rounds,
        ),
        "batch_us": _best(lambda: mb.evaluate_batch(moth, items, n_samples=N_SAMPLES), 4, rounds)
        / BATCH,
    }


def _worker(tree: str, threads: int | None, rounds: int) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=tree)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--rounds", str(rounds)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=40)
    ap.add_argument("--before", help="the python/ directory of main at 6d5bffe")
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
    here = str(Path(__file__).resolve().parents[1] / "python")
    configs = {"now": (here, None), "now, 1 thread": (here, 1)}
    if args.before:
        configs["before"] = (args.before, None)
    runs: dict[str, list[dict[str, float]]] = {k: [] for k in configs}
    for _ in range(3):
        for label, (tree, threads) in configs.items():
            runs[label].append(_worker(tree, threads, args.rounds))
    best = {k: {q: min(r[q] for r in v) for q in v[0]} for k, v in runs.items()}
    for label, r in best.items():
        e, k, b = r["evaluate_us"], r["kernel_us"], r["batch_us"]
        print(
            f"  {label:<14} ({int(r['threads'])} kernel threads): mb.evaluate {e:6.1f} us (the "
            f"kernel call {k:5.1f} us, Python {e - k:5.1f} us); evaluate_batch {b:5.1f} us an "
            f"item: {e / b:.2f}x   [target <= 3x]"
        )
    if "before" in best:
        ratio = best["before"]["evaluate_us"] / best["now"]["evaluate_us"]
        print(f"  mb.evaluate now {ratio:.2f}x faster than before")
    else:
        b = BEFORE
        print(
            f"  before (main at 6d5bffe, this host, recorded): mb.evaluate {b['evaluate_us']:.1f} "
            f"us, batch {b['batch_us']:.1f} us an item, {b['evaluate_us'] / b['batch_us']:.1f}x"
        )
    print(f"load average at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
