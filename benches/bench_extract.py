"""Benchmark: extract kinematics from 10 individuals x 2000 frames (issue 4: "well under a second").

Run: ``python benches/bench_extract.py`` (with ``PYTHONPATH=python`` before the package is
installed). Synthetic hawkmoth tracks (Table S6's Hyles lineata, 39 Hz at 2000 fps, so ~50
wingstrokes per individual) with 0.2 mm digitising noise and 3 % dropped frames are written as
XMALab CSVs first; the bench times reading, extraction, and species averaging separately and
prints the best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from mothbem.io.landmarks import read_landmarks
from mothbem.kinematics.consistent import extraction_consistent
from mothbem.kinematics.extract import average_kinematics, extract_kinematics
from mothbem.kinematics.series import Kinematics
from mothbem.tracks.synthetic import synthesize_tracks

# Table S6 of the SI (Aiello, Sikandar et al. 2021), Hyles lineata, [a0, a1, a2, a3, b1, b2, b3].
HL = {
    "chi": [0.5591, -0.0085, 0.0000, -0.0011, -0.0253, -0.0136, -0.0062],
    "beta": [0.4205, 0.0105, -0.0012, 0.0009, 0.0255, 0.0130, 0.0059],
    "phi": [0.3855, 0.9513, -0.0026, 0.0072, 0.0098, -0.0665, -0.0035],
    "theta": [0.0017, -0.0006, -0.0865, -0.0213, -0.0757, -0.0163, 0.0066],
    "alpha": [1.3867, 0.0927, -0.0398, 0.0188, -0.5601, -0.0825, -0.0510],
    "u": [1.5098, 0.0461, 0.0217, 0.0049, -0.0588, -0.0202, -0.0276],
    "w": [-0.3202, -0.0228, 0.0296, 0.0483, 0.2235, -0.0151, 0.0354],
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--individuals", type=int, default=10)
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    kin = extraction_consistent(Kinematics(38.968, np.radians(-3.0), HL, name="HL"))
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for i in range(args.individuals):
            rec = synthesize_tracks(
                kin.replace(n=38.0 + 0.3 * i),
                duration=(args.frames - 1) / 2000.0,
                fps=2000.0,
                noise=2e-4,
                drop_fraction=0.03,
                seed=i,
            )
            files.append((rec.to_csv(Path(tmp) / f"moth{i:02d}.csv"), rec))
        best = {"read": np.inf, "extract": np.inf, "average": np.inf}
        for _ in range(args.repeat):
            t = time.perf_counter()
            tracks = [
                read_landmarks(p, r.columns, fps=r.fps, unit=r.unit, wind=r.wind) for p, r in files
            ]
            best["read"] = min(best["read"], time.perf_counter() - t)
            t = time.perf_counter()
            sets = [extract_kinematics(tr) for tr in tracks]
            best["extract"] = min(best["extract"], time.perf_counter() - t)
            t = time.perf_counter()
            species = average_kinematics(sets, name="HL")
            _ = (species.bounds, species.table)
            best["average"] = min(best["average"], time.perf_counter() - t)
    n_ws = sum(len(s.all) for s in sets)
    print(
        f"{args.individuals} individuals x {args.frames} frames, {n_ws} wingstrokes "
        f"({len(species.excluded)} excluded); best of {args.repeat}:"
    )
    print(f"  read_landmarks (CSV)         {best['read']:.3f} s")
    print(
        f"  extract_kinematics           {best['extract']:.3f} s "
        f"({1e3 * best['extract'] / n_ws:.2f} ms per wingstroke)"
    )
    print(f"  average + bounds + table     {best['average']:.3f} s")
    print(species)


if __name__ == "__main__":
    main()
