"""``mothbem sensitivity`` run as a program (a subprocess, the installed package's CLI)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import mothbem as mb


def sensitivity(*args, cwd):
    """``python -m mothbem.cli sensitivity ARGS``: (exit code, stdout, stderr)."""
    p = subprocess.run(
        [sys.executable, "-m", "mothbem.cli", "sensitivity", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )
    return p.returncode, p.stdout, p.stderr


@pytest.fixture
def files(tmp_path):
    mb.write_moth(mb.example_moth(), tmp_path / "moth.toml")
    mb.write_kinematics(mb.example_kinematics(), tmp_path / "kin.toml")
    return "moth.toml", "kin.toml"


def test_under_sampled_run_is_not_converged_and_says_why(files, tmp_path):
    # the audit's run: four base points gave S1 = 1.055 +- 5.85 and "converged: True"
    rc, out, err = sensitivity(*files, "--range", "phi_pp=0:0.5", "--n", "4", cwd=tmp_path)
    assert rc == 0, err
    assert out.rstrip().endswith("every CI half-width <= 0.1): False"), out
    assert "> ci_tolerance 0.1" in out
    rc, out, err = sensitivity(
        *files,
        "--range",
        "phi_pp=0:0.5",
        "--n",
        "4",
        "--json",
        "--ci-tolerance",
        "1e3",
        cwd=tmp_path,
    )
    assert rc == 0, err
    rows = json.loads(out)["rows"]
    assert all("ci_tolerance" not in r["reason"] for r in rows)
    assert json.loads(out)["provenance"]["settings"]["ci_tolerance"] == 1e3
