"""Benchmark of the trim search (issue 5): throughput, evaluations per zero, time to 10 zeros.

One run, one moth (the example hawkmoth, 200 strips, the default samples per wingstroke):

1. cost evaluations per second through the batch path (raw ``evaluate_batch`` and the trim's
   own parameter-vector -> residual map), by batch size;
2. for the default method (least squares, with exact Jacobians and with the forward
   differences they replace, in alternating runs) and for bounded Nelder-Mead, with 1, 2 (and
   4) worker threads: wall time to 10 zeros, kernel evaluations used, evaluations per zero;
3. the closest-equilibrium mode against the multi-start pick;
4. the exact Jacobian's samples per wingstroke (128 and the default 64) against forward
   differences over illustrative perturbations of the kinematics: time, evaluations, trims,
   zeros, and how far the chosen zero moves.

0. the trim of section 2 (least squares, exact Jacobians, 1 worker) against the same trim
   before the thin call path (issue 21 point 4; main at 6d5bffe), with its kernel calls and
   the Python time around them: with ``--before DIR`` (the ``python`` directory of a checkout
   of 6d5bffe, with its compiled kernel) both run here, in alternating subprocesses; without,
   the figure recorded on this host (:data:`BEFORE`) is printed beside today's.

Usage: ``python benches/bench_trim.py [--strips 200] [--samples 512] [--repeats 3]
[--cases 16] [--before DIR] [--only-before]``.
The machine's load average is printed first: other processes on the two cores slow it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

import mothbem as mb
from mothbem import _core
from mothbem.equilibrium.bounds import resolve_space
from mothbem.equilibrium.problem import Problem

#: The trim of section 0 at main 6d5bffe (before the thin call path) on this host: AMD EPYC, AVX2
#: only, 2 cores, shared (other engineers' builds running: the figures move by 1.5x over
#: minutes; alternating runs share the drift), 2026-12-24: the fastest of 5 alternating rounds
#: of 5 trims each (83.6 and 87.4 ms in two runs, load average 3.7-5; now 69.5 and 70.1 ms);
#: the kernel calls and the evaluations of the same run.
BEFORE = {"wall_ms": 83.6, "kernel_calls": 103, "evaluations": 554}


def trim_worker(strips: int, samples: int, trims: int) -> dict:
    """The fastest of ``trims`` trims (10 zeros, least squares, exact, 1 worker), with the
    kernel's share: the package imported is whichever ``PYTHONPATH`` names."""
    from mothbem.equilibrium import problem

    moth = mb.example_moth(n_strips=strips)
    kin = mb.example_kinematics()
    acc = {"kernel": 0, "calls": 0, "problem": 0}
    real = {k: getattr(_core, k) for k in ("evaluate_batch", "mean_jacobian")}

    def timed(f, key: str, count: str | None):
        def g(*a, **kw):
            t = time.perf_counter_ns()
            try:
                return f(*a, **kw)
            finally:
                acc[key] += time.perf_counter_ns() - t
                if count:
                    acc[count] += 1

        return g

    for k, f in real.items():  # every module that calls the kernel reads mothbem._core's names
        setattr(_core, k, timed(f, "kernel", "calls"))
    held = getattr(problem.Problem, "held", None)
    if held is not None:  # the trim's problem held in the kernel: time its two calls

        class Timed:
            def __init__(self, inner):
                self.residuals = timed(inner.residuals, "kernel", "calls")
                self.jacobian = timed(inner.jacobian, "kernel", "calls")

        def timed_held(prob):
            if "_timed_held" not in vars(prob):
                vars(prob)["_timed_held"] = Timed(held.__get__(prob))
            return vars(prob)["_timed_held"]

        problem.Problem.held = property(timed_held)
    for name in ("residuals", "jacobian"):
        setattr(problem.Problem, name, timed(getattr(problem.Problem, name), "problem", None))
    run = lambda: _trim(moth, kin, samples, "least_squares", "exact", 1)  # noqa: E731
    run()
    best: dict = {}
    for _ in range(trims):
        for k in acc:
            acc[k] = 0
        t = time.perf_counter_ns()
        r = run()
        wall = time.perf_counter_ns() - t
        if not best or wall < best["wall_ms"] * 1e6:
            best = {
                "wall_ms": wall / 1e6,
                "kernel_ms": acc["kernel"] / 1e6,
                "python_ms": (acc["problem"] - acc["kernel"]) / 1e6,
                "kernel_calls": acc["calls"],
                "evaluations": r.evaluations,
                "zeros": len(r.zeros),
                "distance": r.best.distance,
            }
    return best


def before_after(args) -> None:
    print(
        "\n0. trim, 10 zeros, least squares, exact Jacobians, 1 worker: before (main at "
        "6d5bffe) and now; the fastest of 5 trims in each of 5 alternating rounds"
    )
    here = str(Path(__file__).resolve().parents[1] / "python")
    trees = {"now": here} | ({"before": args.before} if args.before else {})
    if args.only_before:
        trees = {"before": args.before}
    runs: dict[str, list[dict]] = {k: [] for k in trees}
    for _ in range(5):
        for label, tree in trees.items():
            env = dict(os.environ, PYTHONPATH=tree)
            cmd = [sys.executable, str(Path(__file__).resolve()), "--trim-worker",
                   "--strips", str(args.strips), "--samples", str(args.samples)]  # fmt: skip
            out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
            runs[label].append(json.loads(out.stdout.strip().splitlines()[-1]))
    best = {k: min(v, key=lambda r: r["wall_ms"]) for k, v in runs.items()}
    for label, b in best.items():
        print(
            f"   {label:<7} wall {b['wall_ms']:7.1f} ms: kernel {b['kernel_ms']:6.1f} ms in "
            f"{b['kernel_calls']} calls, Python in the solves' residual and Jacobian calls "
            f"{b['python_ms']:5.1f} ms ({b['python_ms'] * 1e3 / b['kernel_calls']:.0f} us a "
            f"call), the rest (scipy, the search) "
            f"{b['wall_ms'] - b['kernel_ms'] - b['python_ms']:5.1f} ms; {b['evaluations']} "
            f"evaluations, {b['zeros']} zeros, best distance {b['distance']:.6f}"
        )
    if "before" in best and "now" in best:
        ratio = best["before"]["wall_ms"] / best["now"]["wall_ms"]
        print(f"   now {ratio:.2f}x faster than before   [target >= 1.3x]")
    elif "now" in best and BEFORE["wall_ms"]:
        print(
            f"   before (recorded on this host): {BEFORE['wall_ms']:.1f} ms; now "
            f"{BEFORE['wall_ms'] / best['now']['wall_ms']:.2f}x faster   [target >= 1.3x]"
        )


def batch_throughput(moth, kin, n_samples: int) -> None:
    print("\n1. cost evaluations per second through the batch path")
    table = kin.as_array()
    for B in (1, 13, 24, 64, 256):
        coeffs = np.repeat(table[None], B, axis=0)
        n = np.full(B, kin.n)
        br = np.full(B, kin.beta_r)
        kw = dict(
            coeffs=coeffs, n=n, beta_r=br, k_L=1.0, k_D=1.0, n_samples=n_samples, with_power=False
        )
        mb.evaluate_batch(moth, **kw)
        reps = max(3, 1500 // B)
        t = time.perf_counter()
        for _ in range(reps):
            mb.evaluate_batch(moth, **kw)
        dt = time.perf_counter() - t
        print(
            f"   evaluate_batch  B={B:4d}: {reps * B / dt:8.0f} evals/s "
            f"({dt / reps * 1e3:7.2f} ms per call)"
        )
    # the trim's own map: normalised parameter vectors -> (B, 7, 7) tables -> residuals
    space = resolve_space(kin, bounds=None, fixed=None, k_L=1.0, k_D=1.0, clip_start=False)
    free = space.free_names
    prob = Problem(moth, kin, space, n_samples=n_samples)
    rng = np.random.default_rng(0)
    for B in (1, len(free), 64):
        X = rng.random((B, len(free)))
        prob.residuals(X)
        reps = max(3, 1500 // B)
        t = time.perf_counter()
        for _ in range(reps):
            prob.residuals(X)
        dt = time.perf_counter() - t
        print(
            f"   trim residuals  B={B:4d}: {reps * B / dt:8.0f} evals/s "
            f"({dt / reps * 1e3:7.2f} ms per call)"
        )


def _trim(moth, kin, n_samples: int, method: str, jacobian: str, workers: int):
    return mb.trim(
        moth,
        kin,
        n_zeros=10,
        seed=0,
        method=method,
        n_samples=n_samples,
        progress=False,
        n_workers=workers,
        solver={"jacobian": jacobian},
    )


def _row(label: str, workers: int, runs: list) -> float:
    wall = statistics.median(r.wall_time for r in runs)
    r = runs[0]
    per_zero = r.evaluations / max(1, len(r.zeros))
    print(
        f"   {label:<15}{workers:>8}{wall:>9.3f}{r.evaluations:>8d}{per_zero:>12.0f}"
        f"{r.evaluations / wall:>9.0f}{r.starts:>8d}{len(r.zeros):>7d}  "
        f"{r.best.max_residual:.1e}, {r.best.distance:.4f}" + ("" if r.trimmed else "  NOT TRIMMED")
    )
    if not r.trimmed:  # why, and what to try
        print(textwrap.indent(r.diagnosis(), "      "))
    return wall


def searches(moth, kin, n_samples: int, repeats: int) -> None:
    print(
        "\n2. time to 10 zeros (seed 0; median of repeats; exact and forward runs alternate, "
        "so that the shared machine's drift falls on both; evaluations are per run)"
    )
    print(
        f"   {'method':<15}{'workers':>8}{'wall s':>9}{'evals':>8}{'evals/zero':>12}"
        f"{'evals/s':>9}{'starts':>8}{'zeros':>7}  best max|eps|, distance"
    )
    for workers in (1, 2, 4):
        runs: dict[str, list] = {"exact": [], "forward": []}
        for _ in range(repeats):
            for jac in runs:
                runs[jac].append(_trim(moth, kin, n_samples, "least_squares", jac, workers))
        walls = {jac: _row(f"ls, {jac}", workers, rs) for jac, rs in runs.items()}
        pairs = [f.wall_time / e.wall_time for e, f in zip(runs["exact"], runs["forward"])]
        print(
            f"   {'':<15}{'':>8}  exact {walls['forward'] / walls['exact']:.2f}x faster "
            f"(ratio of medians; of alternating pairs: median {statistics.median(pairs):.2f}x, "
            f"range {min(pairs):.2f}-{max(pairs):.2f}x)"
        )
    for workers in (1, 2):
        _row("nelder-mead", workers, [_trim(moth, kin, n_samples, "nelder-mead", "exact", workers)])


def closest(moth, kin, n_samples: int) -> None:
    print("\n3. closest equilibrium vs the multi-start pick (least squares, 10 zeros)")
    res = mb.trim(
        moth, kin, n_zeros=10, seed=0, method="closest", n_samples=n_samples, progress=False
    )
    c = res.comparison
    ms = res.multistart
    print(f"   wall {res.wall_time:.2f} s, {res.evaluations} evaluations in all")
    if ms is not None:
        print(f"   multi-start pick: distance {ms.distance:.4f}, max|eps| {ms.max_residual:.1e}")
    print(
        f"   closest         : distance {res.best.distance:.4f}, max|eps| "
        f"{res.best.max_residual:.1e} ({'found' if c['closest_found'] else 'NOT found'})"
    )
    for i, s in enumerate(c["solves"]):
        print(
            f"     solve {i} ({'reference' if i == 0 else 'from a zero'}): distance "
            f"{s['distance']:.4f}, max|eps| {s['max_residual']:.1e}"
        )
    if "normalised_difference" in c:
        diff = c["normalised_difference"]
        top = sorted(diff, key=lambda p: -abs(diff[p]))[:4]
        print(
            "   largest differences (closest - pick, in bound widths): "
            + ", ".join(f"{p} {diff[p]:+.3f}" for p in top)
        )


def _perturbed(kin, rng, spread: float):
    """Illustrative kinematics: the example's Fourier coefficients each scaled by
    ``1 + spread N(0, 1)`` and its frequency by ``1 + 0.05 N(0, 1)`` (not data: a spread of
    starting points for the search, to see whether a result holds beyond one moth's)."""
    table = np.asarray(kin.as_array())
    table = table * (1.0 + spread * rng.standard_normal(table.shape))
    n = kin.n * (1.0 + 0.05 * rng.standard_normal())
    return mb.Kinematics.from_array(n, kin.beta_r, table, name="perturbed (illustrative)")


def jacobian_samples(moth, kin, n_samples: int, cases: int) -> None:
    print(
        f"\n4. exact Jacobian samples over {cases} illustrative perturbations of the kinematics "
        "(coefficients x (1 + 0.2 N(0,1)), seeds 0..; body drag on every third, inertial "
        "forces on every fourth; 1 worker, at most 40 starts; runs alternate)"
    )
    configs: list[tuple[str, int | None]] = [("forward", None), ("exact", 128), ("exact", 64)]
    total = {c: [0.0, 0, 0, 0] for c in configs}  # wall, evaluations, trimmed, zeros
    best: dict[tuple[str, int | None], list[float]] = {c: [] for c in configs}
    rng = np.random.default_rng(0)
    for case in range(cases):
        k = _perturbed(kin, rng, 0.2)
        for jac, js in configs:
            opts: dict = {"jacobian": jac} | ({"jacobian_samples": js} if js else {})
            r = mb.trim(
                moth, k, n_zeros=10, seed=case, max_starts=40, n_samples=n_samples,
                progress=False, n_workers=1, solver=opts, body_drag=case % 3 == 1,
                inertial=case % 4 == 2,
            )  # fmt: skip
            t = total[(jac, js)]
            t[0] += r.wall_time
            t[1] += r.evaluations
            t[2] += int(r.trimmed)
            t[3] += len(r.zeros)
            best[(jac, js)].append(r.best.distance if r.trimmed else np.nan)
    ref = np.array(best[("exact", 128)])
    print(f"   {'Jacobian':<18}{'wall s':>9}{'evals':>9}{'trimmed':>9}{'zeros':>7}  "
          "max |best distance - at 128|")  # fmt: skip
    for c, (wall, evals, trimmed, zeros) in total.items():
        label = c[0] if c[1] is None else f"{c[0]}, {c[1]} samples"
        diff = np.nanmax(np.abs(np.array(best[c]) - ref)) if np.isfinite(ref).any() else np.nan
        print(f"   {label:<18}{wall:>9.2f}{evals:>9d}{trimmed:>9d}{zeros:>7d}  {diff:.1e}")
    fwd = total[("forward", None)][0]
    print(
        "   forward / exact wall time: "
        + ", ".join(f"{fwd / total[c][0]:.2f}x at {c[1]} samples" for c in configs[1:])
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strips", type=int, default=200)
    ap.add_argument("--samples", type=int, default=mb.DEFAULT_N_SAMPLES)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cases", type=int, default=16, help="section 4's perturbed kinematics")
    ap.add_argument("--before", help="section 0: the python/ directory of main at 6d5bffe")
    ap.add_argument("--only-before", action="store_true", help="section 0 alone, before only")
    ap.add_argument("--section0", action="store_true", help="section 0 alone")
    ap.add_argument("--trim-worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.trim_worker:
        print(json.dumps(trim_worker(args.strips, args.samples, 5)))
        return
    moth = mb.example_moth(n_strips=args.strips)
    kin = mb.example_kinematics()
    print(
        f"mothbem trim benchmark: {moth.name}, {args.strips} strips, {args.samples} samples "
        f"per wingstroke, kernel threads {_core.num_threads()}, cpus {os.cpu_count()}, "
        f"load average {', '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    start = mb.evaluate(moth, kin, n_samples=args.samples).residuals
    print(
        f"untrimmed residuals (eps1, eps2, eps3) = ({start[0]:+.4f}, {start[1]:+.4f}, "
        f"{start[2]:+.4f}); default bounds (DEFAULT_BOX), 12 free parameters"
    )
    before_after(args)
    if args.section0 or args.only_before:
        return
    batch_throughput(moth, kin, args.samples)
    searches(moth, kin, args.samples, args.repeats)
    closest(moth, kin, args.samples)
    if args.cases:
        jacobian_samples(moth, kin, args.samples, args.cases)
    print(f"\nload average at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
