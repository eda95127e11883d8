"""Bad input on the command line: exit code 2, one line on stderr naming the file, key or
option at fault, no traceback, and nothing written.

Every subcommand meets the same kinds of fault (missing, unreadable and mistaken files, TOML
values of the wrong type, options out of range); the expected names are written here, not
taken from the code under test.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Any

import pytest

from mothbem.cli.app import main
from mothbem.reference.examples import example_files

FILES = example_files()
MOTH_TEXT = FILES["moth.toml"].read_text(encoding="utf-8")
KIN_TEXT = FILES["kinematics.toml"].read_text(encoding="utf-8")
CSV_TEXT = FILES["landmarks.csv"].read_text(encoding="utf-8")
COLUMNS = (
    "head=head,thorax=thorax_abdomen,hinge_right=hinge_R,wingtip=wingtip_R,"
    "trailing_edge=trailing_edge_R,plumb=plumb_1;plumb_2"
)

# (id, files to write {name: text or bytes}, argv (with {tmp} for the folder), expected name)
CASES: list[tuple[str, dict[str, Any], list[str], str]] = []


def case(cid: str, files: dict[str, Any], argv: list[str], name: str) -> None:
    CASES.append((cid, files, argv, name))


def moth_with(old: str, new: str) -> str:
    assert old in MOTH_TEXT, old
    return MOTH_TEXT.replace(old, new, 1)


def kin_with(old: str, new: str) -> str:
    assert old in KIN_TEXT, old
    return KIN_TEXT.replace(old, new, 1)


GOOD = {"moth.toml": MOTH_TEXT, "kin.toml": KIN_TEXT}

# -- moth files: wrong values and types, key by key ----------------------------------------------
MOTH_FAULTS = {
    "mass string": (("mass = 0.00157", 'mass = "heavy"'), r"body\.mass|mass"),
    "mass negative": (("mass = 0.00157", "mass = -0.00157"), r"mass"),
    "mass zero": (("mass = 0.00157", "mass = 0.0"), r"mass"),
    "mass bool": (("mass = 0.00157", "mass = true"), r"mass"),
    "mass list": (("mass = 0.00157", "mass = [1.0]"), r"mass"),
    "mass date": (("mass = 0.00157", "mass = 2024-01-01"), r"mass"),
    "mass nan": (("mass = 0.00157", "mass = nan"), r"mass"),
    "mass inf": (("mass = 0.00157", "mass = inf"), r"mass"),
    "wing_mass string": (("wing_mass = 3.9250000000000005e-05", 'wing_mass = "x"'), r"wing_mass"),
    "wing_mass too big": (("wing_mass = 3.9250000000000005e-05", "wing_mass = 0.001"), r"mass"),
    "length string": (("length = 0.0455", 'length = "long"'), r"length"),
    "length table": (("length = 0.0455", "length = {a = 1}"), r"length"),
    "hinge string": (("hinge = [\n    0.01,\n    -0.003,\n]", 'hinge = "x"'), r"hinge"),
    "hinge three": (("hinge = [\n    0.01,\n    -0.003,\n]", "hinge = [0.01, 0.0, 0.0]"), r"hinge"),
    "hinge strings": (("hinge = [\n    0.01,\n    -0.003,\n]", 'hinge = ["a", "b"]'), r"hinge"),
    "unit unknown": (('length = "m"', 'length = "inch"'), r"inch"),
    "unit number": (('length = "m"', "length = 3"), r"units\.length|length"),
    "mass unit unknown": (('mass = "kg"', 'mass = "lb"'), r"lb"),
    "angle unit unknown": (('angle = "rad"', 'angle = "grad"'), r"grad"),
    "format wrong": (('format = "mothbem-moth"', 'format = "other"'), r"format"),
    "version wrong": (("version = 1", "version = 7"), r"version"),
    "version string": (("version = 1", 'version = "1"'), r"version"),
    "name number": (('name = "example hawkmoth"', "name = 3"), r"name"),
    "unknown top key": (("version = 1", "version = 1\ncolour = 'brown'"), r"colour"),
    "unknown body key": (("mass = 0.00157", "mass = 0.00157\nlegs = 6"), r"legs"),
    "strips r string": (("r = [", 'r = "x"\nr_old = ['), r"\br\b|r_old"),
    "not toml": (("version = 1", "version = = 1"), r"TOML"),
    "missing body": (("[body]", "[corpse]"), r"body|corpse"),
}
for cid, ((old, new), name) in MOTH_FAULTS.items():
    case(
        f"moth {cid}",
        {"moth.toml": moth_with(old, new), "kin.toml": KIN_TEXT},
        ["evaluate", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml"],
        name,
    )

# -- kinematics files ------------------------------------------------------------------------------
KIN_FAULTS = {
    "n string": (("n = 26.1", 'n = "fast"'), r"\bn\b"),
    "n zero": (("n = 26.1", "n = 0.0"), r"\bn\b"),
    "n negative": (("n = 26.1", "n = -26.1"), r"\bn\b"),
    "n bool": (("n = 26.1", "n = true"), r"\bn\b"),
    "n nan": (("n = 26.1", "n = nan"), r"\bn\b"),
    "beta_r string": (("beta_r = 0.0", 'beta_r = "x"'), r"beta_r"),
    "beta_r inf": (("beta_r = 0.0", "beta_r = inf"), r"beta_r"),
    "angle unit": (('angle_unit = "rad"', 'angle_unit = "grad"'), r"angle_unit"),
    "format": (('format = "mothbem-kinematics"', 'format = "x"'), r"format"),
    "unknown key": (("n = 26.1", "n = 26.1\nspeed = 3"), r"speed"),
    "coeffs short": (("chi = [\n    0.602,", "chi = [\n"), r"chi"),
    "coeffs string": (("chi = [\n    0.602,", 'chi = [\n    "a",'), r"chi"),
    "coeffs table": (("[coeffs]", "[coeffs.x]"), r"coeffs|chi|x"),
    "missing n": (("n = 26.1\n", ""), r"\bn\b"),
    "not toml": (("n = 26.1", "n = [26.1"), r"TOML"),
}
for cid, ((old, new), name) in KIN_FAULTS.items():
    case(
        f"kinematics {cid}",
        {"moth.toml": MOTH_TEXT, "kin.toml": kin_with(old, new)},
        ["evaluate", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml"],
        name,
    )

# -- files of the wrong kind or unreadable ---------------------------------------------------------
READERS = {
    "evaluate moth": ["evaluate", "{tmp}/X", "--kinematics", "{tmp}/kin.toml"],
    "evaluate kinematics": ["evaluate", "{tmp}/moth.toml", "--kinematics", "{tmp}/X"],
    "trim moth": ["trim", "{tmp}/X", "--kinematics", "{tmp}/kin.toml"],
    "report moth": ["report", "{tmp}/X", "--kinematics", "{tmp}/kin.toml", "-o", "{tmp}/r.html"],
    "plot kinematics": ["plot", "kinematics", "--kinematics", "{tmp}/X", "-o", "{tmp}/f.png"],
    "plot wing": ["plot", "wing", "{tmp}/X", "-o", "{tmp}/f.png"],
    "configure base": [
        "configure",
        "{tmp}/X",
        "{tmp}/kin.toml",
        "{tmp}/moth.toml",
        "{tmp}/kin.toml",
    ],
    "configure donor kinematics": [
        "configure",
        "{tmp}/moth.toml",
        "{tmp}/kin.toml",
        "{tmp}/moth.toml",
        "{tmp}/X",
    ],
}
CONTENTS = {
    "missing": None,
    "binary": bytes(range(256)) * 4,
    "utf16": MOTH_TEXT.encode("utf-16"),
    "empty": "",
    "latin1": "name = 'caf\xe9'\n".encode("latin-1"),
}
for rid, argv in READERS.items():
    for kid, content in CONTENTS.items():
        files = dict(GOOD)
        if content is not None:
            files["X"] = content
        case(f"{rid} {kid}", files, argv, r"X")
case(
    "kinematics file given as moth",
    GOOD,
    ["evaluate", "{tmp}/kin.toml", "--kinematics", "{tmp}/kin.toml"],
    r"kin\.toml.*kinematics",
)
case(
    "moth file given as kinematics",
    GOOD,
    ["evaluate", "{tmp}/moth.toml", "--kinematics", "{tmp}/moth.toml"],
    r"moth\.toml.*moth",
)
case("folder as moth", GOOD, ["evaluate", "{tmp}", "--kinematics", "{tmp}/kin.toml"], r"tmp|/")

# -- options ---------------------------------------------------------------------------------
EVAL = ["evaluate", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml"]
for opt, values, name in (
    ("--k-L", ["-1", "0", "nan", "inf"], r"k_L"),
    ("--k-D", ["-1", "0", "nan", "inf"], r"k_D"),
    ("--n-samples", ["0", "-5", "10000000000"], r"n_samples"),
    ("--speed", ["nan", "inf", "-inf"], r"speed|U\b"),
):
    for v in values:
        case(f"evaluate {opt} {v}", GOOD, EVAL + [f"{opt}={v}"], name)
case("evaluate --species unknown", GOOD, ["evaluate", "{tmp}/moth.toml", "--species", "XX"], r"XX")
case("evaluate both kinematics", GOOD, EVAL + ["--species", "HL"], r"--kinematics|--species")
case("evaluate no kinematics", GOOD, ["evaluate", "{tmp}/moth.toml"], r"--kinematics|--species")
case("evaluate --out missing folder", GOOD, EVAL + ["--out", "{tmp}/no/such/t.csv"], r"no/such")
case("evaluate --out is a folder", GOOD, EVAL + ["--out", "{tmp}"], r"folder")

TRIM = ["trim", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml"]
case(
    "trim two moths one kinematics",
    GOOD,
    ["trim", "{tmp}/moth.toml", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml"],
    r"kinematics",
)
case(
    "trim species two moths",
    GOOD,
    ["trim", "{tmp}/moth.toml", "{tmp}/moth.toml", "--species", "HL"],
    r"--species",
)
case("trim condition text", GOOD, TRIM + ["--condition", "fast"], r"--condition")
case("trim condition nan", GOOD, TRIM + ["--condition", "nan"], r"condition")
case("trim n-zeros 0", GOOD, TRIM + ["--n-zeros", "0"], r"n_zeros")
case("trim method", GOOD, TRIM + ["--method", "newton"], r"method")
case("trim bounds missing", GOOD, TRIM + ["--bounds", "{tmp}/nob.toml"], r"nob\.toml")
case("trim bounds without table", GOOD, TRIM + ["--bounds", "{tmp}/kin.toml"], r"bounds")
case(
    "trim save-kinematics into a file",
    {**GOOD, "f.txt": "x"},
    TRIM + ["--save-kinematics", "{tmp}/f.txt"],
    r"f\.txt",
)
case("trim out missing folder", GOOD, TRIM + ["--out", "{tmp}/no/t.csv"], r"no")

KINCMD = [
    "kinematics",
    "{tmp}/tracks.csv",
    "--columns",
    COLUMNS,
    "--fps",
    "2000",
    "--wind=-0.6,-0.4,0",
    "--out-dir",
    "{tmp}/out",
]
TRACKS = {"tracks.csv": CSV_TEXT}
for opt, v, name in (
    ("--fps", "0", r"fps"),
    ("--fps", "-2000", r"fps"),
    ("--fps", "nan", r"fps"),
    ("--unit", "inch", r"inch"),
    ("--wind", "1,2", r"--wind"),
    ("--wind", "a,b,c", r"--wind"),
    ("--gravity", "0,0", r"--gravity"),
    ("--smoothing", "0", r"smoothing"),
    ("--smoothing", "-3", r"smoothing"),
):
    argv = [a for a in KINCMD]
    if opt in argv:
        argv[argv.index(opt) + 1] = v
    elif opt == "--wind":
        argv = [a for a in argv if not a.startswith("--wind")] + [f"--wind={v}"]
    else:
        argv += [opt, v]
    case(f"kinematics {opt} {v}", TRACKS, argv, name)
case(
    "kinematics columns unknown role",
    TRACKS,
    [a if a != COLUMNS else COLUMNS + ",tail=x" for a in KINCMD],
    r"tail",
)
case(
    "kinematics columns missing role",
    TRACKS,
    [a if a != COLUMNS else COLUMNS.replace("wingtip=wingtip_R,", "") for a in KINCMD],
    r"wingtip",
)
case(
    "kinematics columns unknown landmark",
    TRACKS,
    [a if a != COLUMNS else COLUMNS.replace("=head,", "=snout,") for a in KINCMD],
    r"snout",
)
case(
    "kinematics columns not role=name",
    TRACKS,
    [a if a != COLUMNS else "head" for a in KINCMD],
    r"--columns",
)
case(
    "kinematics columns file missing",
    TRACKS,
    [a if a != COLUMNS else "{tmp}/cols.toml" for a in KINCMD],
    r"cols\.toml",
)
case(
    "kinematics columns file binary",
    {**TRACKS, "cols.toml": b"\x00\x01\x02"},
    [a if a != COLUMNS else "{tmp}/cols.toml" for a in KINCMD],
    r"cols\.toml",
)
case(
    "kinematics columns file bad toml",
    {**TRACKS, "cols.toml": "head = = 1"},
    [a if a != COLUMNS else "{tmp}/cols.toml" for a in KINCMD],
    r"cols\.toml",
)
for kid, text in {
    "header only": CSV_TEXT.splitlines()[0] + "\n",
    "empty": "",
    "binary": bytes(range(256)),
    "utf16": CSV_TEXT[:2000].encode("utf-16"),
    "ragged": CSV_TEXT.splitlines()[0] + "\n1 , 2 , 3\n",
    "text cells": CSV_TEXT.splitlines()[0] + "\n" + ",".join(["x"] * 31) + "\n",
    "few frames": "\n".join(CSV_TEXT.splitlines()[:6]) + "\n",
    "2d camera file": "pt1_cam1_X,pt1_cam1_Y\n1,2\n3,4\n",
    "frame 1e12": CSV_TEXT.splitlines()[0] + "\n1000000000000 , " + ",".join(["1"] * 30) + "\n",
}.items():
    case(f"kinematics csv {kid}", {"tracks.csv": text}, KINCMD, r"tracks\.csv")
case("kinematics csv missing", {}, KINCMD, r"tracks\.csv")
case("kinematics out-dir is a file", {**TRACKS, "out": "x"}, KINCMD, r"out")

CONF = ["configure", "{tmp}/moth.toml", "{tmp}/kin.toml", "{tmp}/moth.toml", "{tmp}/kin.toml"]
case("configure unknown part", GOOD, CONF + ["--swap", "legs"], r"legs")
case("configure unknown part in pair", GOOD, CONF + ["--swap", "wing_shape+legs"], r"legs")
case("configure plot into missing folder", GOOD, CONF + ["--plot", "{tmp}/no/f.png"], r"no")
case("configure n-samples 0", GOOD, CONF + ["--n-samples", "0"], r"n_samples")

case(
    "plot output missing folder",
    GOOD,
    ["plot", "forces", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml", "-o", "{tmp}/no/f.png"],
    r"no",
)
case(
    "plot output suffix",
    GOOD,
    ["plot", "forces", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml", "-o", "{tmp}/f.jpg"],
    r"f\.jpg|png|svg",
)
case(
    "plot k-L negative",
    GOOD,
    [
        "plot",
        "forces",
        "{tmp}/moth.toml",
        "--kinematics",
        "{tmp}/kin.toml",
        "--k-L=-1",
        "-o",
        "{tmp}/f.png",
    ],
    r"k_L",
)
case(
    "report output is a folder",
    {**GOOD, "d/x": "x"},
    ["report", "{tmp}/moth.toml", "--kinematics", "{tmp}/kin.toml", "-o", "{tmp}/d"],
    r"d",
)
case(
    "report k-D zero",
    GOOD,
    [
        "report",
        "{tmp}/moth.toml",
        "--kinematics",
        "{tmp}/kin.toml",
        "--k-D",
        "0",
        "-o",
        "{tmp}/r.html",
    ],
    r"k_D",
)
case("species out missing folder", {}, ["species", "--out", "{tmp}/no/s.csv"], r"no")
case("demo out-dir is a file", {"f": "x"}, ["demo", "--out-dir", "{tmp}/f"], r"f")


def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("cid, files, argv, name", CASES, ids=[c[0] for c in CASES])
def test_cli_bad_input(cid, files, argv, name, tmp_path, capsys):
    for fname, content in files.items():
        p = tmp_path / fname
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")
    before = _tree(tmp_path)
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse refuses the usage itself
        rc = exc.code
    out, err = capsys.readouterr()
    assert rc == 2, (rc, out[-500:], err[-500:])
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines, "no message"
    assert re.search(name, lines[-1]), lines
    if not lines[-1].startswith("usage:"):
        assert len(lines) == 1 or all("Warning" in x for x in lines[:-1]), lines
    assert _tree(tmp_path) == before  # nothing written, nothing left behind
    shutil.rmtree(tmp_path, ignore_errors=True)
