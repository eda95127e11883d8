"""The ``mothbem`` command line."""

from __future__ import annotations

import argparse
import sys
from typing import Sequence


def _demo(args: argparse.Namespace) -> int:
    import numpy as np

    from . import evaluate, example_kinematics, example_moth

    moth = example_moth()
    kin = example_kinematics()
    res = evaluate(moth, kin)
    f = res.force_mean / res.weight
    p = res.power
    print(f"{moth!r}\n{kin!r}")
    print(f"mean force / weight (x fwd, z down): Fx={f[0]:+.4f} Fy={f[1]:+.4f} Fz={f[2]:+.4f}")
    print(f"mean pitching moment / (m g r2): {res.residuals[2]:+.4f}")
    print("power (W/kg of total mass): " + ", ".join(
        f"{k}={v:.2f}" for k, v in p.per_kg.items()))
    print(f"induced speed {p.induced_speed:.3f} m/s, Re {p.reynolds:.0f}")
    return 0 if np.all(np.isfinite(res.force_mean)) else 1


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mothbem`` console script; returns the exit code."""
    parser = argparse.ArgumentParser(prog="mothbem", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="evaluate the bundled example hawkmoth and print the results")
    p.set_defaults(func=_demo)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, OSError) as exc:
        print(f"mothbem: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
