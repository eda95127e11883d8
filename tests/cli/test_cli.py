"""The ``mothbem`` command line (issue 6): every subcommand on bundled data, --json and --out
against the Python API, figures and the report, and bad input (one line on stderr, exit code 2,
no traceback, nothing left behind).

Most runs go through ``mothbem.cli.main.main`` in-process (fast); a few go through the installed
``mothbem`` executable to prove the console script works, including the demo, which runs once
per session (a module-scoped fixture) and whose outputs all tests of it share.
"""

from __future__ import annotations

import base64
import csv
import html.parser
import importlib
import json
import math
import re
import shutil
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import tomli_w

import mothbem as mb
from mothbem.cli.app import main
from mothbem.cli.demo import QUICK
from mothbem.exceptions import TrimWarning

PNG = b"\x89PNG\r\n\x1a\n"
EXE = shutil.which("mothbem")
TRIM = importlib.import_module("mothbem.equilibrium")  # the CLI looks trim up here at call time


# -- helpers --------------------------------------------------------------------------------------


def run(capsys, *args):
    """``mothbem ARGS`` in-process: (exit code, stdout, stderr)."""
    capsys.readouterr()
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def run_exe(*args, cwd, timeout=300):
    """``mothbem ARGS`` through the installed console script."""
    assert EXE is not None, "the mothbem console script is not on PATH"
    return subprocess.run(
        [EXE, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=timeout
    )


def assert_clean_error(rc, err, command):
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"mothbem {command}: error: "), err
    assert "Traceback" not in err


def tree(folder: Path) -> list[str]:
    """Everything under ``folder``, hidden files and folders included."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV written by mothbem, skipping its ``#`` provenance lines."""
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def check_png(path: Path) -> None:
    data = Path(path).read_bytes()
    assert data[:8] == PNG and len(data) > 1000
    import matplotlib.image

    img = matplotlib.image.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert float(img[..., :3].std()) > 0.01  # something is drawn


def check_svg(path: Path) -> None:
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg")
    assert sum(1 for el in root.iter() if el.tag.endswith("path")) > 10


class Images(html.parser.HTMLParser):
    """The <img> tags and <h2> headings of an HTML page."""

    def __init__(self):
        super().__init__()
        self.imgs, self.headings, self._h2 = [], [], False

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.imgs.append(dict(attrs))
        self._h2 = tag == "h2"

    def handle_endtag(self, tag):
        self._h2 = False

    def handle_data(self, data):
        if self._h2:
            self.headings.append(data)


def report_images(path: Path) -> tuple[dict[str, bytes], Images]:
    """The figures a report embeds, by their data-file name, decoded from their data URIs."""
    text = Path(path).read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.rstrip().endswith("</html>")
    p = Images()
    p.feed(text)
    out = {}
    for img in p.imgs:
        name = img.get("data-file")
        assert name, f"an embedded figure without data-file: {str(img)[:200]}"
        assert img.get("alt") == name
        src = img["src"]
        assert src.startswith("data:image/"), src[:60]  # embedded: readable offline
        head, b64 = src.split(",", 1)
        assert head.endswith(";base64")
        data = base64.b64decode(b64, validate=True)
        assert data
        if name.endswith(".png"):
            assert head == "data:image/png;base64" and data[:8] == PNG
        else:
            assert head == "data:image/svg+xml;base64"
            assert ET.fromstring(data).tag.endswith("svg")
        assert name not in out, f"{name} embedded twice"
        out[name] = data
    # nothing else on the page points at a file: every figure is embedded
    assert "src='http" not in text and 'src="http' not in text
    assert text.count("<img") == len(out)
    return out, p


# -- inputs, made with the Python API -------------------------------------------------------------


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    moth = mb.example_moth()
    kin = mb.example_kinematics()
    mb.write_moth(moth, d / "moth.toml")
    mb.write_kinematics(kin, d / "kin.toml")
    # a donor for configure: another wing size and the HL Table S6 kinematics
    donor = moth.replace(
        wing=mb.geometry.scale_to(
            moth.wing, length=0.9 * moth.wing.length, area=0.8 * moth.wing.area
        ),
        name="donor",
    )
    mb.write_moth(donor, d / "donor_moth.toml")
    mb.write_kinematics(mb.table_s6_kinematics("HL"), d / "donor_kin.toml")
    recs = []
    for i, name in enumerate(("tracks_a", "tracks_b")):
        rec = mb.synthesize_tracks(kin, n_wingstrokes=4, noise=2e-4, seed=i)
        rec.to_csv(d / f"{name}.csv")
        recs.append(rec)
    # malformed moth files
    (d / "bad.toml").write_text("this is = = not toml [\n")
    data = tomllib.loads((d / "moth.toml").read_text())
    del data["body"]["mass"]
    (d / "nokey.toml").write_text(tomli_w.dumps(data))
    (d / "bad_kin.toml").write_text("n = 25.0\nbeta_r = \n")
    (d / "bad_tracks.csv").write_text("frame,a_X,a_Y\n1,2\nnonsense\n")
    return {
        "dir": d,
        "moth": d / "moth.toml",
        "kin": d / "kin.toml",
        "donor_moth": d / "donor_moth.toml",
        "donor_kin": d / "donor_kin.toml",
        "tracks": [d / "tracks_a.csv", d / "tracks_b.csv"],
        "recs": recs,
        "bad": d / "bad.toml",
        "nokey": d / "nokey.toml",
        "bad_kin": d / "bad_kin.toml",
        "bad_tracks": d / "bad_tracks.csv",
    }


def columns_arg(rec) -> str:
    return ",".join(
        f"{role}={';'.join(name) if isinstance(name, list) else name}"
        for role, name in rec.columns.items()
    )


def vector_arg(v) -> str:
    return ",".join(repr(float(x)) for x in v)


# -- help, version, usage -------------------------------------------------------------------------

COMMANDS = ("species", "evaluate", "kinematics", "trim", "configure", "plot", "report", "demo")


@pytest.mark.parametrize("command", COMMANDS)
def test_help(capsys, command):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: mothbem {command}")


def test_top_level_help_and_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for c in COMMANDS:
        assert c in out
    assert "Exit codes" in out
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"mothbem {mb.__version__}"


def test_usage_errors_exit_2(capsys):
    for argv in ([], ["nonsense"], ["evaluate"], ["plot", "wing", "-o", "x.png"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert "Traceback" not in capsys.readouterr().err


# -- species --------------------------------------------------------------------------------------


def test_species(capsys, tmp_path):
    rc, out, err = run(capsys, "species", "--json", "--out", tmp_path / "species.csv")
    assert rc == 0, err
    rows = json.loads(out)
    assert [r["code"] for r in rows] == list(mb.species())
    for r in rows:
        s4 = mb.table_s4(r["code"])
        assert r["species"] == mb.species()[r["code"]]["species"]
        assert r["n_Hz"] == s4["n"] and r["k_L"] == s4["k_L"] and r["k_D"] == s4["k_D"]
        assert r["My_over_mgr2"] == s4["My_over_mgr2"]
        assert r["inertial_power_W_per_kg"] == mb.table_s5(r["code"])
    hl = next(r for r in rows if r["code"] == "HL")
    assert hl["n_Hz"] == 38.968 and hl["inertial_power_W_per_kg"] == 29.26  # Tables S4, S5
    table = read_csv(tmp_path / "species.csv")
    assert [r["code"] for r in table] == list(mb.species())
    assert float(table[0]["k_D"]) == 2.0  # AF, Table S4
    assert tree(tmp_path) == ["species.csv"]

    rc, out, _ = run(capsys, "species")
    assert rc == 0
    assert "Hyles lineata" in out and "not bundled" in out


def test_console_script(tmp_path):
    """The installed executable: a JSON answer, and a clean failure."""
    p = run_exe("species", "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert len(json.loads(p.stdout)) == 10
    p = run_exe("evaluate", "missing.toml", "--species", "HL", cwd=tmp_path)
    assert_clean_error(p.returncode, p.stderr, "evaluate")
    assert "missing.toml" in p.stderr
    assert tree(tmp_path) == []
    p = subprocess.run(
        [sys.executable, "-m", "mothbem.cli", "--version"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert p.returncode == 0 and p.stdout.strip() == f"mothbem {mb.__version__}"


# -- evaluate -------------------------------------------------------------------------------------


def test_evaluate_json_and_csv(capsys, tmp_path, inputs):
    out_csv = tmp_path / "forces.csv"
    rc, out, err = run(
        capsys,
        "evaluate",
        inputs["moth"],
        "--kinematics",
        inputs["kin"],
        "--json",
        "--out",
        out_csv,
    )
    assert rc == 0, err
    got = json.loads(out)
    moth = mb.read_moth(inputs["moth"])
    kin = mb.read_kinematics(inputs["kin"]).kinematics
    res = mb.evaluate(moth, kin)
    assert got["moth"] == moth.name and got["kinematics"] == kin.name
    assert got["n_samples"] == res.n_samples == mb.DEFAULT_N_SAMPLES
    assert got["k_L"] == 1.0 and got["k_D"] == 1.0
    np.testing.assert_allclose(
        got["force_over_weight"], res.force_mean / res.weight, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(got["force_mean_N"], res.force_mean, rtol=1e-12, atol=0)
    np.testing.assert_allclose(got["moment_mean_Nm"], res.moment_mean, rtol=1e-12, atol=0)
    np.testing.assert_allclose(got["residuals"], res.residuals, rtol=0, atol=1e-12)
    assert got["weight_N"] == pytest.approx(res.weight, rel=1e-15)
    for k, v in res.power.as_dict().items():
        assert got["power_W"][k] == pytest.approx(v, rel=1e-12)
    assert got["induced_speed_m_s"] == pytest.approx(res.power.induced_speed, rel=1e-12)
    for name, comp in res.components.items():
        np.testing.assert_allclose(
            got["components"][name]["force_mean_N"], comp.force_mean, rtol=1e-12, atol=1e-18
        )
    # the same moth straight from the API (the file round trip loses nothing)
    res0 = mb.evaluate(mb.example_moth(), mb.example_kinematics())
    np.testing.assert_allclose(
        got["force_over_weight"], res0.force_mean / res0.weight, rtol=0, atol=1e-12
    )
    # --out: one row per sample of the wingstroke
    rows = read_csv(out_csv)
    assert len(rows) == res.n_samples
    assert list(rows[0]) == [
        "t_s",
        "Fx_N",
        "Fz_N",
        "My_Nm",
        "Fx_inertial_N",
        "Fz_inertial_N",
        "P_inertial_W",
    ]
    col = lambda k: np.array([float(r[k]) for r in rows])  # noqa: E731
    np.testing.assert_allclose(col("t_s"), res.t, rtol=1e-15, atol=0)
    np.testing.assert_allclose(col("Fx_N"), res.force[:, 0], rtol=1e-15, atol=0)
    np.testing.assert_allclose(col("Fz_N"), res.force[:, 2], rtol=1e-15, atol=0)
    np.testing.assert_allclose(col("My_Nm"), res.moment[:, 1], rtol=1e-15, atol=0)
    np.testing.assert_allclose(col("P_inertial_W"), res.inertial_power, rtol=1e-15, atol=0)
    assert col("Fz_N").mean() == pytest.approx(res.force_mean[2], rel=1e-12)
    assert tree(tmp_path) == ["forces.csv"]


def test_evaluate_species_options(capsys, tmp_path, inputs):
    rc, out, err = run(
        capsys,
        "evaluate",
        inputs["moth"],
        "--species",
        "HL",
        "--trimmed",
        "--k-L",
        "0.843",
        "--k-D",
        "1.696",
        "--speed",
        "2",
        "--n-samples",
        "128",
        "--json",
    )
    assert rc == 0, err
    got = json.loads(out)
    kin = mb.reference.table_s4_kinematics("HL").with_forward_speed(2.0)
    res = mb.evaluate(mb.read_moth(inputs["moth"]), kin, k_L=0.843, k_D=1.696, n_samples=128)
    assert got["n_samples"] == 128 and got["k_L"] == 0.843 and got["k_D"] == 1.696
    np.testing.assert_allclose(
        got["force_over_weight"], res.force_mean / res.weight, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(got["residuals"], res.residuals, rtol=0, atol=1e-12)

    rc, out, err = run(capsys, "evaluate", inputs["moth"], "--species", "HL")
    assert rc == 0, err
    res = mb.evaluate(mb.read_moth(inputs["moth"]), mb.table_s6_kinematics("HL"))
    f = res.force_mean / res.weight
    assert f"Fz={f[2]:+.4f}" in out  # the text summary
    assert tree(tmp_path) == []  # nothing written


# -- kinematics -----------------------------------------------------------------------------------


def test_kinematics(capsys, tmp_path, inputs):
    rec = inputs["recs"][0]
    out_dir = tmp_path / "kin_out"
    rc, out, err = run(
        capsys,
        "kinematics",
        *inputs["tracks"],
        "--columns",
        columns_arg(rec),
        "--fps",
        rec.fps,
        "--unit",
        rec.unit,
        f"--wind={vector_arg(rec.wind)}",
        "--name",
        "two moths",
        "--out-dir",
        out_dir,
        "--json",
    )
    assert rc == 0, err
    got = json.loads(out)
    sets = [
        mb.extract_kinematics(mb.read_landmarks(p, r.columns, fps=r.fps, unit=r.unit, wind=r.wind))
        for p, r in zip(inputs["tracks"], inputs["recs"])
    ]
    species = mb.average_kinematics(sets, name="two moths")
    assert got["kept"] == len(species.wingstrokes) >= 4
    assert got["n"] == pytest.approx(species.mean.n, rel=1e-12)
    assert got["beta_r"] == pytest.approx(species.mean.beta_r, rel=1e-12, abs=1e-15)
    for v in mb.VARIABLES:
        np.testing.assert_allclose(got["mean"][v], species.mean.coeffs[v], rtol=1e-12, atol=1e-15)
    assert set(got["bounds"]) == set(species.bounds)
    for k, (lo, hi) in species.bounds.items():
        assert got["bounds"][k] == pytest.approx([lo, hi], rel=1e-12, abs=1e-15)
    # the files it says it writes, and nothing else (no staging leftovers)
    assert f"{out_dir}/kinematics.toml" not in out  # --json: JSON only
    assert tree(tmp_path) == [
        "kin_out",
        "kin_out/kinematics.toml",
        "kin_out/tracks_a_wingstrokes.csv",
        "kin_out/tracks_b_wingstrokes.csv",
    ]
    _rec = mb.read_kinematics(out_dir / "kinematics.toml")
    kin, bounds = _rec.kinematics, _rec.bounds
    np.testing.assert_allclose(kin.as_array(), species.mean.as_array(), rtol=1e-12, atol=1e-15)
    assert bounds is not None and set(bounds) == set(species.bounds)
    meta = tomllib.loads((out_dir / "kinematics.toml").read_text())["meta"]
    assert meta["wingstrokes_kept"] == got["kept"]
    rows = read_csv(out_dir / "tracks_a_wingstrokes.csv")
    assert {int(r["wingstroke"]) for r in rows} >= set(range(len(sets[0].wingstrokes)))
    assert {r["variable"] for r in rows} >= set(mb.VARIABLES)
    # the fitted mean is close to the kinematics the tracks were made from
    truth = mb.example_kinematics()
    assert kin.n == pytest.approx(truth.n, rel=1e-3)
    assert kin.pp("phi") == pytest.approx(truth.pp("phi"), abs=math.radians(2))


def test_kinematics_one_file_text(capsys, tmp_path, inputs):
    rec = inputs["recs"][0]
    plumb = rec.columns["plumb"]
    spec = tmp_path / "columns.json"
    spec.write_text(json.dumps({"columns": rec.columns}))
    out_dir = tmp_path / "k"
    rc, out, err = run(
        capsys,
        "kinematics",
        inputs["tracks"][0],
        "--columns",
        spec,
        "--fps",
        rec.fps,
        f"--wind={vector_arg(rec.wind)}",
        "--out-dir",
        out_dir,
    )
    assert rc == 0, err
    assert isinstance(plumb, list)
    assert f"wrote {out_dir}/kinematics.toml" in out
    assert tree(out_dir) == ["kinematics.toml", "tracks_a_wingstrokes.csv"]


# -- trim -----------------------------------------------------------------------------------------


def test_trim(capsys, tmp_path, inputs):
    out_csv, save = tmp_path / "trim.csv", tmp_path / "trimmed"
    rc, out, err = run(
        capsys,
        "trim",
        inputs["moth"],
        "--kinematics",
        inputs["kin"],
        "--condition",
        "recorded",
        "--condition",
        "2",
        "--n-zeros",
        "2",
        "--json",
        "--out",
        out_csv,
        "--save-kinematics",
        save,
    )
    assert rc == 0, err
    got = json.loads(out)
    moth = mb.read_moth(inputs["moth"])
    kin = mb.read_kinematics(inputs["kin"]).kinematics
    keys = [f"{moth.name} (recorded)", f"{moth.name} (2 m/s)"]
    assert list(got) == keys
    api = {
        k: mb.trim(moth, kin, condition=c, n_zeros=2, seed=0, progress=False)
        for k, c in zip(keys, ("recorded", 2.0))
    }
    for k in keys:
        g, r = got[k], api[k]
        assert g["trimmed"] is True and r.trimmed
        assert g["status"] == "complete" and g["interrupted"] is False
        assert g["max_abs_eps"] == max(abs(e) for e in g["residuals"])
        assert g["diagnosis"].startswith("TRIMMED") and g["suggestions"] == []
        assert g["at_bounds"] == r.at_bounds
        assert g["provenance"]["status"] == "complete"
        assert g["provenance"]["settings"]["evaluations"] == g["evaluations"]
        assert [i["path"] for i in g["provenance"]["inputs"]] == [
            str(inputs["moth"]),
            str(inputs["kin"]),
        ]
        assert max(abs(e) for e in g["residuals"]) <= 0.01
        assert g["zeros"] == len(r.zeros) == 2
        np.testing.assert_allclose(g["residuals"], r.best.residuals, rtol=1e-9, atol=1e-12)
        assert g["k_L"] == pytest.approx(r.best.k_L, rel=1e-9)
        assert g["k_D"] == pytest.approx(r.best.k_D, rel=1e-9)
        for name, v in r.best.params.items():
            assert g["params"][name] == pytest.approx(v, rel=1e-9, abs=1e-12)
    # --out: the Table S4 layout, one column per moth and condition
    rows = read_csv(out_csv)
    assert list(rows[0]) == ["quantity", "unit", *keys]
    by_q = {r["quantity"]: r for r in rows}
    for q in ("Fx_over_mg", "Fz_over_mg", "My_over_mgr2", "n", "phi_pp", "k_L", "k_D"):
        assert q in by_q
    for k in keys:
        assert float(by_q["k_L"][k]) == pytest.approx(got[k]["k_L"], rel=1e-12)
        assert float(by_q["Fx_over_mg"][k]) == pytest.approx(got[k]["residuals"][0], abs=1e-12)
        assert float(by_q["n"][k]) == pytest.approx(got[k]["params"]["n"], rel=1e-12)
    assert by_q["phi_pp"]["unit"] == "deg"
    for k in keys:  # the status rows
        assert by_q["trimmed"][k] == "1"
        assert float(by_q["max_abs_eps"][k]) == got[k]["max_abs_eps"]
    head = [ln for ln in out_csv.read_text().splitlines() if ln.startswith("#")]
    assert head[0].startswith("# mothbem ") and "status: complete" in head[0]
    assert f"# input: {inputs['moth']} sha256=" in "\n".join(head)
    for key in ("trim_method", "bounds", "active_bounds", "zeros_found", "evaluations", "tol"):
        assert any(ln.startswith(f"# {key}: ") for ln in head), key
    # --save-kinematics: the trimmed kinematics, which re-evaluate to the reported residuals
    files = sorted(p.name for p in save.iterdir())
    assert files == sorted(f"{re.sub(r'[^A-Za-z0-9._-]', '_', k)}_trimmed.toml" for k in keys)
    for f in files:
        k = keys[0] if "recorded" in f else keys[1]
        tk = mb.read_kinematics(save / f).kinematics
        meta = tomllib.loads((save / f).read_text())["meta"]
        assert meta["trimmed"] is True and meta["k_L"] == got[k]["k_L"]
        assert meta["status"] == "complete" and meta["max_abs_eps"] == got[k]["max_abs_eps"]
        assert meta["provenance"]["settings"]["zeros_found"] == 2
        res = mb.evaluate(moth, tk, k_L=meta["k_L"], k_D=meta["k_D"])
        np.testing.assert_allclose(res.residuals, got[k]["residuals"], rtol=0, atol=1e-9)
        if "2_m_s" in f:
            assert tk.mean("u") == 2.0
    assert tree(tmp_path) == sorted(["trim.csv", "trimmed", *(f"trimmed/{f}" for f in files)])


def test_trim_text(capsys, tmp_path, inputs):
    """Without --json: the text summary, nothing written."""
    rc, out, err = run(
        capsys,
        "trim",
        inputs["moth"],
        "--kinematics",
        inputs["kin"],
        "--n-zeros",
        "1",
        "--method",
        "least_squares",
    )
    assert rc == 0, err
    assert "TRIMMED" in out and "NOT TRIMMED" not in out
    assert tree(tmp_path) == []


def test_trim_negative_answer_exits_1(capsys, tmp_path, inputs, monkeypatch):
    """A search that finds no equilibrium is exit code 1, with its (untrimmed) answer written."""
    real = TRIM.trim

    def hopeless(*args, **kwargs):  # one start, cut short
        return real(*args, **{**kwargs, "max_starts": 1, "solver": {"max_local_evaluations": 3}})

    monkeypatch.setattr(TRIM, "trim", hopeless)
    rc, out, err = run(
        capsys,
        "trim",
        inputs["moth"],
        "--kinematics",
        inputs["kin"],
        "--json",
        "--out",
        tmp_path / "t.csv",
    )
    assert rc == 1, err
    got = json.loads(out)
    assert [g["trimmed"] for g in got.values()] == [False]
    (g,) = got.values()
    assert g["status"] == "not trimmed" and g["stop_reason"] == "max_starts"
    assert g["diagnosis"].startswith("NOT TRIMMED") and g["suggestions"]
    assert g["max_abs_eps"] == max(abs(e) for e in g["residuals"]) > 0.01
    rows = {r["quantity"]: r for r in read_csv(tmp_path / "t.csv")}
    (col,) = got
    assert rows["trimmed"][col] == "0" and float(rows["max_abs_eps"][col]) == g["max_abs_eps"]
    assert "status: not trimmed" in (tmp_path / "t.csv").read_text().splitlines()[0]
    # the text output prints the diagnosis; the saved kinematics say UNTRIMMED
    save = tmp_path / "saved"
    rc, out, err = run(
        capsys, "trim", inputs["moth"], "--kinematics", inputs["kin"], "--save-kinematics", save
    )
    assert rc == 1, err
    assert "NOT TRIMMED" in out and "best residuals: eps1 = " in out and "try:" in out
    assert "stopped: every start was used (max_starts), after 1 start(s)" in out
    (f,) = save.iterdir()
    assert f.name.endswith("_UNTRIMMED.toml") and "trimmed" not in f.name
    meta = tomllib.loads(f.read_text())["meta"]
    assert meta["trimmed"] is False and meta["status"] == "not trimmed"
    assert meta["max_abs_eps"] == pytest.approx(g["max_abs_eps"], rel=1e-12)


def test_trim_search_flags_reach_the_search(capsys, tmp_path, inputs, monkeypatch):
    """--max-starts, --max-time, --max-evaluations, --n-workers, --bounds-margin, --free,
    --jacobian, --jacobian-samples."""
    real, seen = TRIM.trim, []

    def spy(*args, **kwargs):
        seen.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(TRIM, "trim", spy)
    kin = mb.example_kinematics()
    bounds = {"n": (kin.n * 0.9, kin.n * 1.1), "phi_pp": (kin.pp("phi") * 0.95, kin.pp("phi"))}
    kfile = mb.write_kinematics(kin, tmp_path / "k.toml", bounds=bounds)
    flags = ["--max-starts", "3", "--max-time", "30", "--max-evaluations", "5000"]
    flags += ["--n-workers", "1", "--bounds-margin", "0.25", "--free", "chi_pp, beta_pp"]
    flags += ["--jacobian-samples", "32"]
    rc, out, err = run(capsys, "trim", inputs["moth"], "--kinematics", kfile, "--json", *flags)
    assert rc in (0, 1), err
    (kw,) = seen
    assert kw["max_starts"] == 3 and kw["max_time"] == 30.0 and kw["max_evaluations"] == 5000
    assert kw["n_workers"] == 1 and kw["bounds_margin"] == 0.25
    assert kw["fixed"] == [] and kw["clip_start"] is True
    assert kw["solver"] == mb.TrimOptions(jacobian="exact", jacobian_samples=32)
    (g,) = json.loads(out).values()
    s = g["provenance"]["settings"]
    assert s["max_starts"] == 3 and s["bounds_margin"] == 0.25 and s["fixed"] == []
    assert s["solver_options"]["jacobian"] == "exact" and s["jacobian_samples"] == 32
    w = kin.n * 0.2
    assert s["bounds"]["n"] == [kin.n * 0.9 - 0.25 * w, kin.n * 1.1 + 0.25 * w]
    assert "chi_pp" in g["params"] and "chi_pp" in s["bounds"]  # freed: searched over
    seen.clear()
    rc, out, err = run(capsys, "trim", inputs["moth"], "--kinematics", kfile, "--json")
    (kw,) = seen
    assert kw["fixed"] == ["beta_pp", "chi_pp"] and kw["bounds_margin"] == 0.0
    assert kw["max_starts"] == 200 and kw["max_time"] is None and kw["n_workers"] is None
    assert kw["solver"] == mb.TrimOptions()  # exact, at min(n_samples, 64)
    (g,) = json.loads(out).values()
    assert g["provenance"]["settings"]["jacobian_samples"] == 64


def test_trim_jacobian_flag_gives_the_libraries_forward_difference_search(capsys, inputs):
    """--jacobian forward: the same search as mb.trim(..., solver={"jacobian": "forward"})."""
    moth, kin = mb.read_moth(inputs["moth"]), mb.read_kinematics(inputs["kin"]).kinematics
    direct = mb.trim(
        moth, kin, n_zeros=3, seed=0, n_workers=1, progress=False, solver={"jacobian": "forward"}
    )
    flags = ["--n-zeros", "3", "--n-workers", "1", "--jacobian", "forward", "--json"]
    rc, out, err = run(capsys, "trim", inputs["moth"], "--kinematics", inputs["kin"], *flags)
    assert rc == 0, err
    (g,) = json.loads(out).values()
    s = g["provenance"]["settings"]
    assert s["solver_options"]["jacobian"] == "forward" and s["jacobian_samples"] is None
    assert g["evaluations"] == direct.evaluations
    assert g["residuals"] == pytest.approx(list(direct.best.residuals), abs=1e-15)


@pytest.mark.parametrize(
    "flags, match",
    [
        (["--max-starts", "0"], "--max-starts"),
        (["--max-time", "0"], "--max-time"),
        (["--max-time", "-2"], "--max-time"),
        (["--max-time", "nan"], "--max-time"),
        (["--max-evaluations", "0"], "--max-evaluations"),
        (["--n-workers", "0"], "--n-workers"),
        (["--bounds-margin", "-0.1"], "--bounds-margin"),
        (["--bounds-margin", "inf"], "--bounds-margin"),
        (["--free", "n"], "--free"),
        (["--free", ","], "--free"),
        (["--free", "chi_pp,phi_pp"], "--free"),
        (["--jacobian-samples", "0"], "--jacobian-samples"),
        (["--jacobian", "exakt"], "--jacobian"),
    ],
)
def test_trim_bad_search_flags(capsys, tmp_path, inputs, flags, match):
    rc, out, err = run(capsys, "trim", inputs["moth"], "--kinematics", inputs["kin"], *flags)
    assert_clean_error(rc, err, "trim")
    assert match in err
    assert tree(tmp_path) == []


def test_trim_warns_of_bounds_from_few_wingstrokes(capsys, tmp_path, inputs, monkeypatch):
    """A kinematics file whose [meta] says 4 wingstrokes: a TrimWarning, bounds as given."""
    real = TRIM.trim

    def quick(*args, **kwargs):
        return real(*args, **{**kwargs, "max_starts": 1, "solver": {"max_local_evaluations": 2}})

    monkeypatch.setattr(TRIM, "trim", quick)
    kin = mb.example_kinematics()
    bounds = {"n": (kin.n * 0.9, kin.n * 1.1)}
    few = mb.write_kinematics(
        kin, tmp_path / "few.toml", bounds=bounds, meta={"wingstrokes_kept": 4}
    )
    many = mb.write_kinematics(
        kin, tmp_path / "many.toml", bounds=bounds, meta={"wingstrokes_kept": 40}
    )

    def trim_warnings(*args):
        rc, out, err = run(capsys, "trim", inputs["moth"], "--json", *args)
        assert rc in (0, 1), err
        # the command line prints each warning as one line on stderr (mothbem.cli.messages)
        found = [x for x in err.splitlines() if x.endswith(f"({TrimWarning.__name__})")]
        return found, json.loads(out)

    found, got = trim_warnings("--kinematics", few)
    assert len(found) == 1 and "from 4 wingstroke(s)" in found[0]
    assert "NOT widened" in found[0] and "--bounds-margin" in found[0]
    (g,) = got.values()
    assert g["provenance"]["settings"]["bounds"]["n"] == list(bounds["n"])  # not widened
    assert g["provenance"]["settings"]["bounds_count"] == 4
    assert trim_warnings("--kinematics", many)[0] == []
    assert trim_warnings("--kinematics", few, "--bounds-margin", "0.1")[0] == []
    # --bounds FILE: the wingstrokes behind that file's bounds count
    found, _ = trim_warnings("--kinematics", many, "--bounds", few)
    assert len(found) == 1 and "from 4 wingstroke(s)" in found[0]


# -- configure ------------------------------------------------------------------------------------


def test_configure(capsys, tmp_path, inputs):
    fig, out_csv = tmp_path / "configs.png", tmp_path / "configs.csv"
    rc, out, err = run(
        capsys,
        "configure",
        inputs["moth"],
        inputs["kin"],
        inputs["donor_moth"],
        inputs["donor_kin"],
        "--swap",
        "wing_size",
        "--swap",
        "kinematics+frequency",
        "--n-samples",
        "128",
        "--json",
        "--out",
        out_csv,
        "--plot",
        fig,
    )
    assert rc == 0, err
    got = json.loads(out)
    base = (mb.read_moth(inputs["moth"]), mb.read_kinematics(inputs["kin"]).kinematics)
    donor = (mb.read_moth(inputs["donor_moth"]), mb.read_kinematics(inputs["donor_kin"]).kinematics)
    _, rows = mb.compare(base, donor, [("wing_size",), ("kinematics", "frequency")], n_samples=128)
    assert (
        [g["configuration"] for g in got]
        == [r["configuration"] for r in rows]
        == ["base", "donor", "donor wing_size", "donor kinematics + frequency"]
    )
    for g, r in zip(got, rows):
        assert set(g) == set(r)
        for k, v in r.items():
            if k != "configuration":
                assert g[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
    # the base configuration is the base moth evaluated alone
    res = mb.evaluate(*base, n_samples=128)
    assert got[0]["Fz_over_mg"] == pytest.approx(res.residuals[1] - 1.0, abs=1e-12)
    table = read_csv(out_csv)
    assert [t["configuration"] for t in table] == [g["configuration"] for g in got]
    assert float(table[2]["Fx_over_mg"]) == pytest.approx(got[2]["Fx_over_mg"], rel=1e-12)
    check_png(fig)
    assert tree(tmp_path) == ["configs.csv", "configs.png"]


# -- plot -----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "what, kin_args, suffix",
    [
        ("wing", [], "png"),
        ("wing", [], "svg"),
        ("kinematics", ["--species", "HL"], "png"),
        ("kinematics", ["--kinematics", "KIN"], "svg"),
        ("forces", ["--kinematics", "KIN"], "png"),
        ("forces", ["--species", "AF", "--trimmed", "--k-L", "0.915", "--k-D", "2"], "svg"),
        ("inertial", ["--kinematics", "KIN", "--speed", "1.5"], "png"),
        ("inertial", ["--species", "HL"], "svg"),
    ],
)
def test_plot(capsys, tmp_path, inputs, what, kin_args, suffix):
    path = tmp_path / f"{what}.{suffix}"
    moth = [] if what == "kinematics" else [inputs["moth"]]
    kin_args = [inputs["kin"] if a == "KIN" else a for a in kin_args]
    rc, out, err = run(capsys, "plot", what, *moth, *kin_args, "-o", path)
    assert rc == 0, err
    assert out.strip() == f"wrote {path}"
    (check_png if suffix == "png" else check_svg)(path)
    assert tree(tmp_path) == [path.name]


# -- report ---------------------------------------------------------------------------------------

BASE_FIGURES = {"wing.png", "kinematics.png", "forces.png", "aero_inertial.png", "moment_power.png"}


def trim_figures(*labels: str) -> set[str]:
    """The figures the report adds per trim condition."""
    kinds = ("trimmed_forces", "trimmed_moment_power", "kinematics_comparison")
    return {f"{k}_{label}.png" for k in kinds for label in labels}


def test_report(capsys, tmp_path, inputs):
    path = tmp_path / "report.html"
    rc, out, err = run(
        capsys, "report", inputs["moth"], "--kinematics", inputs["kin"], "--k-L", "0.9", "-o", path
    )
    assert rc == 0, err
    assert out.strip() == f"wrote {path}"
    assert tree(tmp_path) == ["report.html"]  # figures embedded, their folder removed
    figs, page = report_images(path)
    assert set(figs) == BASE_FIGURES
    for data in figs.values():
        assert len(data) > 1000
    for h in ("Morphometrics", "Kinematics", "Figures"):
        assert h in page.headings
    assert any(h.startswith("Evaluation (k_L = 0.900") for h in page.headings)
    text = path.read_text()
    moth = mb.read_moth(inputs["moth"])
    res = mb.evaluate(moth, mb.read_kinematics(inputs["kin"]).kinematics, k_L=0.9)
    assert f"<td>{res.residuals[0]:.4g}</td>" in text  # Fx / mg
    assert f"<td>{res.power.per_kg['total']:.4g}</td>" in text
    assert moth.name in text


def test_report_with_trim(capsys, tmp_path, inputs):
    path = tmp_path / "report.html"
    rc, out, err = run(
        capsys,
        "report",
        inputs["moth"],
        "--kinematics",
        inputs["kin"],
        "--trim",
        "--condition",
        "recorded",
        "--condition",
        "2",
        "-o",
        path,
    )
    assert rc == 0, err
    assert tree(tmp_path) == ["report.html"]
    figs, page = report_images(path)
    assert set(figs) == BASE_FIGURES | trim_figures("recorded_speed", "2_m_s")
    assert "Trim search" in page.headings
    assert "Power, trimmed at recorded speed" in page.headings
    assert "Power, trimmed at 2 m/s" in page.headings
    assert "NOT trimmed" not in path.read_text()


# -- bad input ------------------------------------------------------------------------------------


def _bad_cases():
    """(id, command, argv with placeholders): W = the (empty) output folder, I:<key> = input."""
    cases = []
    for key in ("missing", "bad", "nokey"):
        cases += [
            (
                f"evaluate-{key}",
                ["evaluate", f"I:{key}", "--kinematics", "I:kin", "--out", "W/e.csv"],
            ),
            (f"report-{key}", ["report", f"I:{key}", "--species", "HL", "-o", "W/r.html"]),
            (f"plot-wing-{key}", ["plot", "wing", f"I:{key}", "-o", "W/w.png"]),
            (
                f"trim-{key}",
                [
                    "trim",
                    f"I:{key}",
                    "--kinematics",
                    "I:kin",
                    "--n-zeros",
                    "2",
                    "--out",
                    "W/t.csv",
                    "--save-kinematics",
                    "W/tk",
                ],
            ),
            (
                f"configure-{key}",
                [
                    "configure",
                    "I:moth",
                    "I:kin",
                    f"I:{key}",
                    "I:kin",
                    "--out",
                    "W/c.csv",
                    "--plot",
                    "W/c.png",
                ],
            ),
        ]
    cases += [
        (
            "evaluate-bad-kinematics",
            ["evaluate", "I:moth", "--kinematics", "I:bad_kin", "--out", "W/e.csv"],
        ),
        (
            "evaluate-missing-kinematics",
            ["evaluate", "I:moth", "--kinematics", "I:missing", "--json"],
        ),
        (
            "kinematics-missing-csv",
            [
                "kinematics",
                "I:missing",
                "--columns",
                "COLUMNS",
                "--fps",
                "2000",
                "--out-dir",
                "W/k",
            ],
        ),
        (
            "kinematics-bad-csv",
            [
                "kinematics",
                "I:bad_tracks",
                "--columns",
                "COLUMNS",
                "--fps",
                "2000",
                "--out-dir",
                "W/k",
            ],
        ),
        (
            "kinematics-bad-columns",
            ["kinematics", "I:tracks", "--columns", "head", "--fps", "2000", "--out-dir", "W/k"],
        ),
        (
            "kinematics-bad-wind",
            [
                "kinematics",
                "I:tracks",
                "--columns",
                "COLUMNS",
                "--fps",
                "2000",
                "--wind",
                "1,2",
                "--out-dir",
                "W/k",
            ],
        ),
        # unknown species code
        ("evaluate-species", ["evaluate", "I:moth", "--species", "XX", "--out", "W/e.csv"]),
        ("plot-species", ["plot", "kinematics", "--species", "XX", "-o", "W/k.png"]),
        ("report-species", ["report", "I:moth", "--species", "XX", "-o", "W/r.html"]),
        (
            "trim-species",
            ["trim", "I:moth", "--species", "XX", "--out", "W/t.csv", "--save-kinematics", "W/tk"],
        ),
        ("evaluate-species-lowercase", ["evaluate", "I:moth", "--species", "hl"]),
        # output paths that cannot be written (a folder that does not exist)
        ("species-nodir", ["species", "--out", "W/nodir/s.csv"]),
        ("evaluate-nodir", ["evaluate", "I:moth", "--species", "HL", "--out", "W/nodir/e.csv"]),
        (
            "kinematics-nodir",
            [
                "kinematics",
                "I:tracks",
                "--columns",
                "COLUMNS",
                "--fps",
                "2000",
                "--out-dir",
                "W/nodir/k",
            ],
        ),
        (
            "trim-out-nodir",
            ["trim", "I:moth", "--kinematics", "I:kin", "--n-zeros", "2", "--out", "W/nodir/t.csv"],
        ),
        (
            "trim-save-nodir",
            [
                "trim",
                "I:moth",
                "--kinematics",
                "I:kin",
                "--n-zeros",
                "2",
                "--out",
                "W/t.csv",
                "--save-kinematics",
                "W/nodir/tk",
            ],
        ),
        (
            "configure-plot-nodir",
            [
                "configure",
                "I:moth",
                "I:kin",
                "I:donor_moth",
                "I:donor_kin",
                "--out",
                "W/c.csv",
                "--plot",
                "W/nodir/c.png",
            ],
        ),
        (
            "configure-out-nodir",
            [
                "configure",
                "I:moth",
                "I:kin",
                "I:donor_moth",
                "I:donor_kin",
                "--out",
                "W/nodir/c.csv",
                "--plot",
                "W/c.png",
            ],
        ),
        (
            "configure-bad-swap",
            [
                "configure",
                "I:moth",
                "I:kin",
                "I:donor_moth",
                "I:donor_kin",
                "--swap",
                "wings",
                "--out",
                "W/c.csv",
                "--plot",
                "W/c.png",
            ],
        ),
        ("plot-nodir", ["plot", "wing", "I:moth", "-o", "W/nodir/w.png"]),
        ("plot-bad-suffix", ["plot", "forces", "I:moth", "--species", "HL", "-o", "W/f.jpeg"]),
        ("report-nodir", ["report", "I:moth", "--species", "HL", "-o", "W/nodir/r.html"]),
        (
            "report-trim-nodir",
            ["report", "I:moth", "--kinematics", "I:kin", "--trim", "-o", "W/nodir/r.html"],
        ),
        ("demo-nodir", ["demo", "--quick", "--out-dir", "W/nodir/demo"]),
        ("demo-file", ["demo", "--quick", "--out-dir", "I:moth"]),
        ("evaluate-out-is-folder", ["evaluate", "I:moth", "--species", "HL", "--out", "I:dir"]),
    ]
    return cases


@pytest.mark.parametrize("argv", [c[1] for c in _bad_cases()], ids=[c[0] for c in _bad_cases()])
def test_bad_input(capsys, tmp_path, inputs, argv):
    work = tmp_path / "work"
    work.mkdir()
    before = tree(inputs["dir"])
    subs = {
        "I:missing": str(inputs["dir"] / "missing.toml"),
        "I:dir": str(inputs["dir"]),
        "I:tracks": str(inputs["tracks"][0]),
        "COLUMNS": columns_arg(inputs["recs"][0]),
    }
    args = []
    for a in argv:
        if a in subs:
            a = subs[a]
        elif a.startswith("I:"):
            a = str(inputs[a[2:]])
        elif a.startswith("W/"):
            a = str(work / a[2:])
        args.append(a)
    rc, out, err = run(capsys, *args)
    assert_clean_error(rc, err, argv[0])
    assert tree(work) == []  # nothing written, no temp files
    assert tree(tmp_path) == ["work"]
    assert tree(inputs["dir"]) == before  # nor next to the inputs
    if "--json" in argv:
        assert out == ""


def test_bad_input_messages(capsys, inputs, tmp_path):
    """The one line says what is wrong."""
    cases = [
        (["evaluate", inputs["dir"] / "missing.toml", "--species", "HL"], "missing.toml"),
        (["evaluate", inputs["bad"], "--species", "HL"], "TOML"),
        (["evaluate", inputs["nokey"], "--species", "HL"], "mass"),
        (["evaluate", inputs["moth"], "--species", "XX"], "unknown species code 'XX'"),
        (
            ["evaluate", inputs["moth"], "--species", "HL", "--out", tmp_path / "no" / "e.csv"],
            "does not exist",
        ),
    ]
    for argv, needle in cases:
        rc, _, err = run(capsys, *argv)
        assert rc == 2 and needle in err, err


# -- demo: one run per session, through the console script ----------------------------------------


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    parent = tmp_path_factory.mktemp("demo")
    out_dir = parent / "out"
    proc = run_exe("demo", "--quick", "--out-dir", "out", cwd=parent, timeout=600)
    return {"proc": proc, "dir": out_dir, "parent": parent}


#: What the fixture's ``demo --quick`` trims: file tags of its conditions, as the demo names them.
QUICK_LABELS = [label for _, label in QUICK.conditions]
QUICK_TAGS = ["recorded" if label.startswith("recorded") else "2ms" for label in QUICK_LABELS]
QUICK_FIGS = [label.replace(" ", "_").replace("/", "_") for label in QUICK_LABELS]


def individuals(d: Path) -> list[int]:
    """The numbers of the demo's synthetic individuals, from its landmark files."""
    return sorted(int(p.name.split("_")[1]) for p in d.glob("individual_*_landmarks.csv"))


def test_demo_runs_and_trims(demo):
    proc = demo["proc"]
    assert "Traceback" not in proc.stderr
    assert proc.returncode == 0, (
        f"demo exit code {proc.returncode} (1: a trim found no "
        f"equilibrium)\n{proc.stdout[-3000:]}\n{proc.stderr[-2000:]}"
    )
    assert "wrote out/" in proc.stdout


def test_demo_files(demo):
    assert demo["proc"].returncode in (0, 1), demo["proc"].stderr
    d = demo["dir"]
    assert tree(demo["parent"]) == ["out", *(f"out/{n}" for n in tree(d))]  # no staging left
    n_ind = len(individuals(d))
    assert n_ind == QUICK.individuals >= 3  # several synthetic individuals
    svgs = {"kinematics.svg", "forces.svg"} if QUICK.svg else set()
    expected = {
        "moth.toml",
        "kinematics.toml",
        "trim_table.csv",
        "report.html",
        *(f"trimmed_{tag}.toml" for tag in QUICK_TAGS),
        *svgs,
        *BASE_FIGURES,
        *trim_figures(*QUICK_FIGS),
        "segmentation.png",
        *(f"individual_{i}_landmarks.csv" for i in range(1, n_ind + 1)),
        *(f"individual_{i}_wingstrokes.csv" for i in range(1, n_ind + 1)),
    }
    assert set(tree(d)) == expected
    for name in expected:
        assert (d / name).stat().st_size > 0, name
    for name in svgs:
        check_svg(d / name)
    for name in expected:
        if name.endswith(".png"):
            check_png(d / name)


def test_demo_inputs_and_kinematics(demo):
    d = demo["dir"]
    moth = mb.read_moth(d / "moth.toml")
    ref = mb.example_moth()
    assert moth.name == ref.name and moth.body.mass == ref.body.mass
    np.testing.assert_array_equal(moth.wing.c, ref.wing.c)
    _rec = mb.read_kinematics(d / "kinematics.toml")
    kin, bounds = _rec.kinematics, _rec.bounds
    assert bounds is not None and set(bounds) == set(mb.kinematics.BOUND_NAMES)
    for lo, hi in bounds.values():
        assert lo <= hi
    lo, hi = bounds["n"]
    assert lo < kin.n < hi  # three individuals' frequencies differ
    truth = mb.example_kinematics()
    assert kin.n == pytest.approx(truth.n, rel=0.05)
    for i in individuals(d):
        header = (d / f"individual_{i}_landmarks.csv").read_text().splitlines()[0]
        assert "wingtip" in header and "plumb" in header


def test_demo_trim_table_matches_trimmed_kinematics(demo):
    d = demo["dir"]
    moth = mb.read_moth(d / "moth.toml")
    rows = read_csv(d / "trim_table.csv")
    cols = list(rows[0])
    assert cols[:2] == ["quantity", "unit"] and len(cols) == 2 + len(QUICK_TAGS)
    by_q = {r["quantity"]: r for r in rows}
    for col, tag in zip(cols[2:], QUICK_TAGS):
        kin = mb.read_kinematics(d / f"trimmed_{tag}.toml").kinematics
        meta = tomllib.loads((d / f"trimmed_{tag}.toml").read_text())["meta"]
        assert float(by_q["k_L"][col]) == pytest.approx(meta["k_L"], rel=1e-12)
        assert float(by_q["k_D"][col]) == pytest.approx(meta["k_D"], rel=1e-12)
        assert float(by_q["n"][col]) == pytest.approx(kin.n, rel=1e-12)
        res = mb.evaluate(moth, kin, k_L=meta["k_L"], k_D=meta["k_D"])
        for q, e in zip(("Fx_over_mg", "Fz_over_mg", "My_over_mgr2"), res.residuals):
            table_value = float(by_q[q][col])
            if q == "Fz_over_mg":
                table_value += 1.0  # Table S4 prints Fz / mg = eps2 - 1
            assert table_value == pytest.approx(e, abs=1e-9), (tag, q)
        if tag == "2ms":
            assert kin.mean("u") == 2.0
        if meta["trimmed"]:
            assert max(abs(e) for e in res.residuals) <= 0.01


def test_demo_report(demo):
    d = demo["dir"]
    figs, page = report_images(d / "report.html")
    assert set(figs) == BASE_FIGURES | trim_figures(*QUICK_FIGS) | {"segmentation.png"}
    for name, data in figs.items():  # the embedded figure is the file beside it
        assert (d / name).read_bytes() == data
    for h in ("Morphometrics", "Kinematics", "Trim search", "Figures"):
        assert h in page.headings
    assert "illustrative" in (d / "report.html").read_text()


def test_evaluate_outputs_carry_provenance(capsys, tmp_path, inputs):
    """--out's CSV starts with the provenance lines and --json has the same record: version,
    input files with their sha256 (checked with hashlib here), the model's settings."""
    import hashlib

    out_csv = tmp_path / "forces.csv"
    rc, out, err = run(
        capsys,
        "evaluate",
        inputs["moth"],
        "--kinematics",
        inputs["kin"],
        "--k-L",
        "0.9",
        "--json",
        "--out",
        out_csv,
    )
    assert rc == 0, err
    prov = json.loads(out)["provenance"]
    assert prov["mothbem"] == mb.__version__ and prov["status"] == "complete"
    digests = {d["path"]: d["sha256"] for d in prov["inputs"]}
    for key in ("moth", "kin"):
        want = hashlib.sha256(Path(inputs[key]).read_bytes()).hexdigest()
        assert digests[str(inputs[key])] == want
    st = prov["settings"]
    assert st["k_L"] == 0.9 and st["k_D"] == 1.0 and st["n_samples"] == mb.DEFAULT_N_SAMPLES
    assert st["n_strips"] == len(mb.read_moth(inputs["moth"]).wing.r)
    assert st["constants"] == {
        "rho": 1.184,
        "mu": 1.849e-5,
        "g": 9.81,
        "rho_body": 1000.0,
        "k_induced": 1.2,
    }
    assert st["model_options"] == {
        "added_mass": "potential_flow",
        "pitch_rate": "planar",
        "spanwise_flow": "kept",
    }
    head = [x for x in out_csv.read_text().splitlines() if x.startswith("#")]
    assert head[0].startswith(f"# mothbem {mb.__version__}")
    assert any(x.startswith("# input: ") and digests[str(inputs["moth"])] in x for x in head)
    assert "# k_L: 0.9" in head


def test_every_subcommand_has_a_description_and_every_option_help():
    import argparse

    from mothbem.cli.app import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    missing = []
    for name, sp in sub.choices.items():
        if not sp.description:
            missing.append(f"{name}: no description")
        for action in sp._actions:
            if not isinstance(action, argparse._HelpAction) and not action.help:
                missing.append(f"{name} {action.option_strings or action.dest}: no help")
    assert missing == []
