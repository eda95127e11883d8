"""Benchmark of sweeps (issue "At scale", item 6): evaluations and trims, locally and on a
2-worker Dask LocalCluster.

1. a 10,000-case evaluate sweep, local (target <= 10 s on 2 cores);
2. trims: ``--trims`` cases (default 100), local thread pool, extrapolated to 1,000 (target
   <= 5 min on 2 cores); ``--full`` runs the 1,000;
3. the same two sweeps on a ``LocalCluster(n_workers=2, threads_per_worker=1)``: wall time and
   speed-up over local (the cluster's start-up not counted), and a check that the numbers
   are identical.

Usage: ``python benches/bench_sweep.py [--cases 10000] [--trims 100] [--full] [--no-cluster]``.
The machine (``lscpu`` model name, cores) and its load average are printed first.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time

import numpy as np

import mothbem as mb


def machine() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        model = next(
            (ln.split(":", 1)[1].strip() for ln in out.splitlines() if ln.startswith("Model name")),
            "unknown CPU",
        )
    except (OSError, subprocess.CalledProcessError):
        model = "unknown CPU"
    cores = len(os.sched_getaffinity(0))
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    return f"{model}, {cores} core(s) available, load average {load}"


def grid(cases: int) -> dict[str, np.ndarray]:
    side = int(round(cases**0.5))
    return {"n": np.linspace(22.0, 30.0, side), "alpha_mean": np.linspace(1.2, 1.6, cases // side)}


def trim_grid(count: int) -> dict[str, np.ndarray]:
    """A grid of exactly ``count`` cases: phi_pp x mass, the sides the divisor pair of
    ``count`` nearest its square root (1,000 = 25 x 40)."""
    side = max(d for d in range(1, int(count**0.5) + 1) if count % d == 0)
    return {
        "phi_pp": np.linspace(1.85, 2.15, side),
        "mass": np.linspace(1.45e-3, 1.7e-3, count // side),
    }


def timed(fn, *args, **kw):
    t = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--trims", type=int, default=100)
    ap.add_argument("--full", action="store_true", help="run 1,000 trims, not --trims")
    ap.add_argument("--no-cluster", action="store_true")
    args = ap.parse_args()
    trims = 1000 if args.full else args.trims
    moth, kin = mb.example_moth(), mb.example_kinematics()
    print(f"machine: {machine()}")
    print(f"moth: {moth.wing.n_strips} strips, {mb.DEFAULT_N_SAMPLES} samples per wingstroke")
    mb.sweep(moth, kin, {"n": [25.0]}, progress=False)  # warm-up

    vary = grid(args.cases)
    ev, t_ev = timed(mb.sweep, moth, kin, vary, progress=False)
    assert (ev.status == "ok").all()
    print(
        f"\n1. evaluate sweep, local: {len(ev):,} cases in {t_ev:.2f} s "
        f"({len(ev) / t_ev:,.0f} cases/s; target <= 10 s)"
    )

    tv = trim_grid(trims)
    tr, t_tr = timed(mb.sweep, moth, kin, tv, task="trim", progress=False)
    per = t_tr / len(tr)
    print(
        f"\n2. trim sweep, local ({len(os.sched_getaffinity(0))} threads): {len(tr)} trims in "
        f"{t_tr:.1f} s ({per:.3f} s a trim; {int(tr.trimmed.sum())} trimmed)"
    )
    print(
        f"   1,000 trims: {'measured' if trims == 1000 else 'extrapolated'} "
        f"{per * 1000:.0f} s (target <= 300 s)"
    )
    if args.no_cluster:
        return
    from distributed import Client, LocalCluster

    cluster, t_up = timed(
        LocalCluster, n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with Client(cluster) as client:
        mb.sweep(moth, kin, {"n": [25.0]}, client=client, progress=False)  # warm the workers
        ev2, t_ev2 = timed(
            mb.sweep, moth, kin, vary, client=client, chunk_size=1250, progress=False
        )
        tr2, t_tr2 = timed(mb.sweep, moth, kin, tv, task="trim", client=client, progress=False)
    cluster.close()
    same = ev2.drop(columns="message").equals(ev.drop(columns="message")) and tr2.equals(tr)
    print(f"\n3. LocalCluster(2 workers x 1 thread), started in {t_up:.1f} s (not counted):")
    print(f"   evaluate: {t_ev2:.2f} s, speed-up over local {t_ev / t_ev2:.2f}x")
    print(f"   trims:    {t_tr2:.1f} s, speed-up over local {t_tr / t_tr2:.2f}x")
    print(f"   numbers identical to the local sweeps: {same}")


if __name__ == "__main__":
    main()
