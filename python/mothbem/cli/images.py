"""``mothbem outline``: a photograph or scan of a wing to an outline CSV."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from mothbem._util.files import check_writable
from mothbem.cli.common import EXIT_OK, CliError, emit


def register(sub: Any) -> None:
    """Add the ``outline`` subcommand."""
    p = sub.add_parser(
        "outline",
        help="a photograph or scan of a wing to an outline CSV (needs mothbem[images])",
        description="Trace a wing photographed or scanned on a contrasting background (Otsu's "
        "threshold, the region under the hinge-tip line, holes filled, the contour simplified "
        "within --area-tol) and write its outline in mm, with the hinge and tip, as the CSV "
        "Outline.from_csv and moth files read. --hind-hinge/--hind-tip trace a hindwing in the "
        "same image (it must not touch the forewing) into --hind-out.",
    )
    p.add_argument("image", metavar="IMAGE", help="the photograph or scan (PNG, TIFF, JPEG)")
    scale = p.add_mutually_exclusive_group(required=True)
    scale.add_argument("--scale", type=float, metavar="PX_PER_MM", help="pixels per mm")
    scale.add_argument(
        "--scale-bar",
        metavar="X0,Y0,X1,Y1",
        help="end points of a scale bar in the image, pixels (with --scale-bar-length)",
    )
    p.add_argument("--scale-bar-length", type=float, metavar="MM", help="the scale bar's length")
    p.add_argument("--hinge", required=True, metavar="X,Y", help="the hinge, pixels (col,row)")
    p.add_argument("--tip", required=True, metavar="X,Y", help="the wing tip, pixels (col,row)")
    p.add_argument("--hind-hinge", metavar="X,Y", help="a hindwing's hinge in the same image")
    p.add_argument("--hind-tip", metavar="X,Y", help="the hindwing's tip")
    p.add_argument("--hind-out", metavar="HIND.csv", help="the hindwing's outline CSV")
    p.add_argument(
        "--area-tol",
        type=float,
        default=1e-3,
        help="largest relative area change of the simplification (default 0.001)",
    )
    p.add_argument("--figure", metavar="FIG.png", help="also draw the contour over the image")
    p.add_argument("--out", required=True, metavar="WING.csv", help="the outline CSV")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run)


def _numbers(flag: str, text: str, k: int) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != k:
        raise CliError(f"{flag} must be {k} numbers separated by commas, got {text!r}")
    return vals


def run(args: argparse.Namespace) -> int:
    """Trace the image and write the outline(s)."""
    from mothbem.geometry.image import read_wing_image
    from mothbem.geometry.outline_csv import write_outline_csv

    hinges = [_numbers("--hinge", args.hinge, 2)]
    tips = [_numbers("--tip", args.tip, 2)]
    hind = (args.hind_hinge, args.hind_tip, args.hind_out)
    if any(v is not None for v in hind):
        if any(v is None for v in hind):
            raise CliError("a hindwing needs all of --hind-hinge, --hind-tip and --hind-out")
        hinges.append(_numbers("--hind-hinge", args.hind_hinge, 2))
        tips.append(_numbers("--hind-tip", args.hind_tip, 2))
    if args.scale_bar is not None and args.scale_bar_length is None:
        raise CliError("--scale-bar needs --scale-bar-length (mm)")
    bar = None
    if args.scale_bar is not None:
        v = _numbers("--scale-bar", args.scale_bar, 4)
        bar = [v[:2], v[2:]]
    outs = [Path(args.out)] + ([Path(args.hind_out)] if len(hinges) == 2 else [])
    for o in outs + ([Path(args.figure)] if args.figure else []):
        check_writable(o)
    if args.figure:
        from mothbem.output.figures import figure_format

        figure_format(args.figure)
    result = read_wing_image(
        args.image,
        hinge=hinges if len(hinges) == 2 else hinges[0],
        tip=tips if len(tips) == 2 else tips[0],
        scale=args.scale,
        scale_bar=bar,
        scale_bar_length=args.scale_bar_length,
        area_tol=args.area_tol,
    )
    note = f"traced from {Path(args.image).name} at {result.scale:.6g} px/mm by mothbem outline"
    for outline, path in zip(result.outlines, outs):
        write_outline_csv(outline, path, comment=note)
    if args.figure:
        result.figure(args.figure)
    rows: list[dict[str, Any]] = [
        {
            "name": o.name,
            "file": str(path),
            "area_mm2": o.area * 1e6,
            "length_mm": o.length * 1e3,
            "points": len(o.xy),
            "area_change": change,
        }
        for o, path, change in zip(result.outlines, outs, result.area_change)
    ]
    text = "\n".join(
        f"{r['name']}: {r['points']} points, length {r['length_mm']:.3f} mm, area "
        f"{r['area_mm2']:.2f} mm^2 (simplification {100 * r['area_change']:+.3f} %) -> {r['file']}"
        for r in rows
    )
    emit(args, {"scale_px_per_mm": result.scale, "outlines": rows}, None, text)
    return EXIT_OK


__all__ = ["register", "run"]
