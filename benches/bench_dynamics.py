"""Benchmark of the flight dynamics (issue 22): mb.stability of one equilibrium (target 20 ms)
and a 100-wingbeat longitudinal simulation (target 2 s), on the example hawkmoth trimmed at
the recorded speed; a 16-case stability sweep; the independent solve_ivp integrator over a few
wingbeats and the collocation's accuracy against it.

Usage: ``python benches/bench_dynamics.py [--repeats 5] [--wingbeats 100]``.
The machine's load average is printed first: other processes on the two cores slow it.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
import warnings

import numpy as np

import mothbem as mb

CPU_TIMES: list[float] = []


def _timed(fn, repeats: int) -> tuple[float, float, object]:
    """Best and median wall time; the best CPU time of the process goes to CPU_TIMES (on a
    loaded host the wall time includes waiting for a core)."""
    times, cpu, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    CPU_TIMES.append(min(cpu))
    return min(times), statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--wingbeats", type=int, default=100)
    args = ap.parse_args()
    print(
        f"CPU: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
        f"load average {os.getloadavg()}"
    )
    moth, kin = mb.example_moth(), mb.example_kinematics()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mb.MothbemWarning)
        trim = mb.trim(moth, kin, progress=False, n_zeros=1, body_drag=True, inertial=True)
        # hovering (u = w = 0, constant body angle): its unstable mode doubles in ~15
        # wingbeats, so a 100-wingbeat flight stays within the bounds from a small disturbance
        c = kin.coeffs
        hover = kin.replace(coeffs={"chi": c["chi"][0], "u": 0.0, "w": 0.0})
        hover_trim = mb.trim(moth, hover, progress=False, n_zeros=1, body_drag=True, inertial=True)
    best, med, s = _timed(lambda: mb.stability(moth, trim), args.repeats)
    print(
        "\nmb.stability (512 samples; 4 states + 9 controls in one exact pass, 4 lateral "
        "states in a second): "
        f"best {best * 1e3:.1f} ms, median {med * 1e3:.1f} ms, CPU {CPU_TIMES[-1] * 1e3:.1f} ms "
        "(target 20 ms)"
    )
    print(s)
    for n in (64, 128):
        best, med, sim = _timed(
            lambda n=n: mb.simulate(
                moth,
                hover_trim,
                wingbeats=args.wingbeats,
                n_samples=n,
                perturbation={"u": 1e-4},
                bounds={"speed": 50.0, "chi": 10.0, "q": 1e4},
            ),
            max(1, args.repeats // 2),
        )
        calls = sim.settings["kernel_calls"]
        print(
            f"\nmb.simulate (hovering), collocation, {n} phases, {args.wingbeats} wingbeats: best "
            f"{best:.2f} s, median {med:.2f} s, CPU {CPU_TIMES[-1]:.2f} s (target 2 s); {calls} "
            "kernel calls "
            f"({calls / max(sim.wingbeats, 1):.1f} a wingbeat); {sim.status}, "
            f"{sim.wingbeats} wingbeats flown"
        )
    grid = {"n": np.linspace(24.0, 28.0, 4), "wing_scale": np.linspace(0.9, 1.1, 4)}
    warnings.simplefilter("ignore", mb.exceptions.NotEquilibriumWarning)  # said in the rows
    best, med, frame = _timed(
        lambda: mb.sweep(moth, kin, grid, task="stability", progress=False, n_workers=2),
        max(1, args.repeats // 2),
    )
    print(
        f"\nmb.sweep(task='stability'), 16 cases as given, 512 samples, 2 threads: best "
        f"{best * 1e3:.0f} ms ({best / 16 * 1e3:.1f} ms a case), median {med * 1e3:.0f} ms; "
        f"{int(frame.status.eq('ok').sum())} ok"
    )
    wb = 3
    t0 = time.perf_counter()
    ivp = mb.simulate(moth, trim, wingbeats=wb, integrator="solve_ivp", rtol=1e-6)
    t_ivp = time.perf_counter() - t0
    print(
        f"\nmb.simulate, solve_ivp (RK45, rtol 1e-6), {wb} wingbeats: {t_ivp:.2f} s, "
        f"{ivp.settings['kernel_calls']} kernel calls"
    )
    for n in (64, 128, 512):
        col = mb.simulate(moth, trim, wingbeats=wb, n_samples=n)
        scale = np.array([1.0, 1.0, 10.0, 0.1])
        err = np.abs((col.state[-1] - ivp.state[-1]) / scale).max()
        print(
            f"  collocation at {n} phases: end state off solve_ivp's by {err:.2e} "
            "(of 1 m/s, 10 rad/s, 0.1 rad)"
        )


if __name__ == "__main__":
    main()
