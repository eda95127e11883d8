"""``mothbem report --stability`` through the real command line: the flight-dynamics section,
its numbers the library's, its figure embedded and rendered by headless Chromium."""

from __future__ import annotations

import re
import shutil
import subprocess
import warnings
from pathlib import Path

import pytest

import mothbem as mb
from tests.cli_process import run_cli

EXAMPLE = Path(mb.__file__).parent / "reference" / "data" / "example"
MOTH, KIN = EXAMPLE / "moth.toml", EXAMPLE / "kinematics.toml"
CHROMIUM = next(
    (shutil.which(n) for n in ("chromium", "chromium-browser") if shutil.which(n)), None
)


def test_report_stability_section(tmp_path):
    page = tmp_path / "report.html"
    p = run_cli(
        "report",
        MOTH,
        "--kinematics",
        KIN,
        "--trim",
        "--n-zeros",
        "1",
        "--stability",
        "-o",
        page,
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    html = page.read_text()
    assert "Flight dynamics at recorded speed" in html
    assert "lateral modes: analysed" in html and "estimated" in html
    assert "controllability rank 4 of 8" in html
    # the library on the same trim (the report's: n_zeros 1, seed 0, defaults)
    moth, kin = mb.read_moth(MOTH), mb.read_kinematics(KIN).kinematics
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mb.MothbemWarning)
        res = mb.trim(moth, kin, n_zeros=1, progress=False)
    s = mb.stability(moth, res)
    for m in s.modes:
        assert m.name in html
        # the table prints 4 significant digits
        assert f"{m.eigenvalue.real:.4g}" in html
    if CHROMIUM is None:
        pytest.skip("headless Chromium is not installed")
    dom = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--virtual-time-budget=10000",
            "--dump-dom",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert dom.returncode == 0
    assert len(re.findall(r"<img [^>]*>", dom.stdout)) == html.count("<img ")
    assert "eigenvalues and mode shapes at recorded speed" in dom.stdout
