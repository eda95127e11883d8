"""``mothbem kinematics`` takes what the Python API takes: a columns file's fps, unit, wind and
max_gap (options override them), no silent still air, and --max-gap."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mothbem as mb
from mothbem.cli.app import main
from mothbem.reference.examples import example_files

FILES = example_files()


def _run(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def _api_mean(**overrides):
    import tomllib

    cfg = tomllib.loads(FILES["columns.toml"].read_text(encoding="utf-8"))
    kw = {"fps": cfg["fps"], "unit": cfg["unit"], "wind": cfg["wind"], **overrides}
    tracks = mb.read_landmarks(FILES["landmarks.csv"], cfg["columns"], **kw)
    return mb.extract_kinematics(tracks).mean


def test_columns_file_settings_are_used(tmp_path, capsys):
    """The bundled columns.toml gives fps, unit and wind: no flag needed, same as the API."""
    rc, out, err = _run(
        capsys,
        "kinematics",
        FILES["landmarks.csv"],
        "--columns",
        FILES["columns.toml"],
        "--out-dir",
        tmp_path / "k",
        "--json",
    )
    assert rc == 0, err
    got = json.loads(out)
    want = _api_mean()
    assert got["n"] == pytest.approx(want.n, rel=1e-12)
    for v in mb.VARIABLES:
        np.testing.assert_allclose(got["mean"][v], want.coeffs[v], rtol=1e-10, atol=1e-14)


def test_options_override_the_columns_file(tmp_path, capsys):
    rc, out, err = _run(
        capsys,
        "kinematics",
        FILES["landmarks.csv"],
        "--columns",
        FILES["columns.toml"],
        "--still-air",
        "--out-dir",
        tmp_path / "k",
        "--json",
    )
    assert rc == 0, err
    got = json.loads(out)
    want = _api_mean(wind=(0.0, 0.0, 0.0))
    np.testing.assert_allclose(got["mean"]["u"], want.coeffs["u"], rtol=1e-10, atol=1e-14)
    # still air is not the tunnel's wind: the mean forward speed differs by the wind's speed
    tunnel = _api_mean()
    assert abs(want.coeffs["u"][0] - tunnel.coeffs["u"][0]) > 0.3


def test_no_silent_still_air(tmp_path, capsys):
    import tomllib

    cfg = tomllib.loads(FILES["columns.toml"].read_text(encoding="utf-8"))
    cols = ",".join(
        f"{k}={';'.join(v) if isinstance(v, list) else v}" for k, v in cfg["columns"].items()
    )
    rc, out, err = _run(
        capsys,
        "kinematics",
        FILES["landmarks.csv"],
        "--columns",
        cols,
        "--fps",
        "2000",
        "--out-dir",
        tmp_path / "k",
    )
    assert rc == 2
    assert "--wind" in err and "--still-air" in err
    assert not (tmp_path / "k").exists()
    rc, out, err = _run(
        capsys,
        "kinematics",
        FILES["landmarks.csv"],
        "--columns",
        cols,
        "--out-dir",
        tmp_path / "k",
        "--still-air",
    )
    assert rc == 2 and "--fps" in err


def test_max_gap_option_reaches_the_reader(tmp_path, capsys):
    """A gap of 5 frames in a required landmark: refused with the default max_gap of 3,
    filled with --max-gap 5."""
    lines = FILES["landmarks.csv"].read_text(encoding="utf-8").splitlines()
    header = [c.strip() for c in lines[0].split(",")]
    cols = [i for i, c in enumerate(header) if c.startswith("wingtip_R_")]
    for row in range(20, 25):
        cells = lines[row].split(",")
        for i in cols:
            cells[i] = " NaN "
        lines[row] = ",".join(cells)
    csv = tmp_path / "gappy.csv"
    csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    rc, _, err = _run(
        capsys, "kinematics", csv, "--columns", FILES["columns.toml"], "--out-dir", tmp_path / "a"
    )
    assert rc == 2 and "gappy.csv" in err
    rc, _, err = _run(
        capsys,
        "kinematics",
        csv,
        "--columns",
        FILES["columns.toml"],
        "--max-gap",
        "5",
        "--out-dir",
        tmp_path / "b",
    )
    assert rc == 0, err


def test_kinematics_file_records_provenance_and_exclusions(tmp_path, capsys):
    import hashlib
    import tomllib

    rc, out, err = _run(
        capsys,
        "kinematics",
        FILES["landmarks.csv"],
        "--columns",
        FILES["columns.toml"],
        "--out-dir",
        tmp_path / "k",
        "--json",
    )
    assert rc == 0, err
    doc = tomllib.loads((tmp_path / "k" / "kinematics.toml").read_text(encoding="utf-8"))
    meta = doc["meta"]
    prov = meta["provenance"]
    digests = {d["path"]: d["sha256"] for d in prov["inputs"]}
    for key in ("landmarks.csv", "columns.toml"):
        assert digests[str(FILES[key])] == hashlib.sha256(FILES[key].read_bytes()).hexdigest()
    cfg = tomllib.loads(FILES["columns.toml"].read_text(encoding="utf-8"))
    assert prov["settings"]["fps"] == cfg["fps"] and prov["settings"]["smoothing"] == 10
    assert prov["settings"]["wind"] == cfg["wind"]
    got = json.loads(out)
    assert meta["wingstrokes_excluded"] == len(got["excluded"]) == len(meta.get("excluded", []))
    for a, b in zip(meta.get("excluded", []), got["excluded"]):
        assert a["wingstroke"] == b["wingstroke"] and a["reasons"] == b["reasons"]
