"""``mothbem demo``: the whole analysis on the bundled example hawkmoth.

1. The example moth (published Manduca sexta numbers plus illustrative shape, wing mass and
   hinge: :mod:`mothbem.examples`) is written as a moth file.
2. Three synthetic individuals fly variants of the example kinematics (illustrative: each
   individual's frequency, sweep amplitude, mean feathering and body angle differ by a few per
   cent); each is recorded as an XMALab-style landmark CSV at 2000 fps with 0.2 mm digitising
   noise, dropped frames, a tilted plumb line and a 0.7 m/s tunnel wind
   (:func:`mothbem.synthetic.synthesize_tracks`).
3. The CSVs are read back and turned into per-wingstroke Fourier kinematics, a species average
   and the trim bounds (:mod:`mothbem.landmarks`, :mod:`mothbem.extract`).
4. The average is evaluated; the trim search runs at the recorded speed and at 2 m/s; the
   trimmed kinematics are evaluated for their powers.
5. Figures (PNG and SVG) and one HTML report are written to the output folder, atomically (the
   folder's files appear only when every step has succeeded).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

#: Illustrative per-individual variations: (relative n, d phi_pp rad, d alpha_mean rad,
#: d chi_mean rad).
INDIVIDUALS = ((1.00, 0.00, 0.00, 0.00), (1.04, 0.06, -0.04, 0.03), (0.96, -0.05, 0.05, -0.03))


def _individual(kin: Any, var: tuple[float, float, float, float], i: int) -> Any:
    dn, dphi, dalpha, dchi = var
    k = kin.replace(n=kin.n * dn, name=f"individual {i + 1}")
    k = k.with_mean_pp("phi", pp=k.pp("phi") + dphi)
    k = k.with_mean_pp("alpha", mean=k.mean("alpha") + dalpha)
    return k.with_mean_pp("chi", mean=k.mean("chi") + dchi)


def run_demo(out_dir: Path, *, quick: bool = False, seed: int = 0) -> int:
    """Run the demo into ``out_dir``; returns the exit code (0, or 1 if a trim failed)."""
    from . import figures
    from .cli import _staged_dir, build_report
    from .examples import example_kinematics, example_moth
    from .extract import average_kinematics, extract_kinematics
    from .kinematics_io import write_kinematics
    from .landmarks import read_landmarks
    from .model import evaluate
    from .moth_io import write_moth
    from .synthetic import synthesize_tracks
    from .trim import trim, trim_table

    t_start = time.perf_counter()
    moth = example_moth()
    truth = example_kinematics()
    print(f"moth: {moth!r}")
    with _staged_dir(out_dir) as stage:
        write_moth(moth, stage / "moth.toml")
        sets = []
        for i, var in enumerate(INDIVIDUALS):
            rec = synthesize_tracks(_individual(truth, var, i), n_wingstrokes=6, noise=2e-4,
                                    drop_fraction=0.02, max_drop_run=2, seed=seed + i)
            csv = stage / f"individual_{i + 1}_landmarks.csv"
            rec.to_csv(csv)
            tracks = read_landmarks(csv, rec.columns, fps=rec.fps, unit=rec.unit, wind=rec.wind)
            ks = extract_kinematics(tracks, name=f"individual {i + 1}")
            ks.to_csv(stage / f"individual_{i + 1}_wingstrokes.csv")
            sets.append(ks)
            print(f"  {ks!r}")
        species = average_kinematics(sets, name="example hawkmoth")
        kin = species.mean
        write_kinematics(kin, stage / "kinematics.toml", bounds=species.bounds,
                         meta={"note": "fitted from synthetic landmark tracks (illustrative)"})
        res = evaluate(moth, kin)
        f = res.force_mean / res.weight
        print(f"evaluate (mean kinematics): Fx/mg={f[0]:+.4f} Fz/mg={f[2]:+.4f} "
              f"My/(mg r2)={res.residuals[2]:+.4f}")
        print("  power (W/kg): " + ", ".join(f"{k}={v:.2f}" for k, v in res.power.per_kg.items()))
        trims = {}
        for cond, label in (("recorded", "recorded speed"), (2.0, "2 m/s")):
            t = trim(moth, kin, bounds=species.bounds, condition=cond,
                     n_zeros=3 if quick else 10, seed=seed, progress=False)
            trims[label] = t
            print(f"trim at {label}: {t!r}")
        rows = [dict(r) for r in _rows(trim_table(trims))]
        from .cli import _write_rows_csv
        _write_rows_csv(stage / "trim_table.csv", rows)
        for label, t in trims.items():
            tag = "recorded" if label.startswith("recorded") else "2ms"
            write_kinematics(t.best.kinematics, stage / f"trimmed_{tag}.toml",
                             meta={"k_L": t.best.k_L, "k_D": t.best.k_D,
                                   "trimmed": bool(t.trimmed)})
            tres = evaluate(moth, t.best.kinematics, k_L=t.best.k_L, k_D=t.best.k_D)
            print(f"  trimmed at {label}: power (W/kg) "
                  + ", ".join(f"{k}={v:.2f}" for k, v in tres.power.per_kg.items()))
        figures.plot_kinematics(kin, [w.kinematics for s in sets for w in s.wingstrokes],
                                path=stage / "kinematics.svg")
        figures.plot_forces(res, path=stage / "forces.svg")
        build_report(stage / "report.html", moth, kin, res, trims=trims, figure_dir=stage,
                     wingstrokes=[w.kinematics for s in sets for w in s.wingstrokes],
                     notes=["The example moth is built on published Manduca sexta numbers; "
                            "its planform shape, wing mass, hinge and kinematics are "
                            "illustrative, and the landmark tracks are synthetic."])
    print(f"wrote {out_dir}/ (moth.toml, landmark CSVs, kinematics.toml, trim_table.csv, "
          f"figures, report.html) in {time.perf_counter() - t_start:.1f} s")
    return 0 if all(t.trimmed for t in trims.values()) else 1


def _rows(table: Any) -> list[dict[str, Any]]:
    from .cli import _table_rows
    return _table_rows(table)
