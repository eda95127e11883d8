"""``mothbem stability`` and ``mothbem simulate`` through the real command line (a subprocess),
their files read back against the library's numbers."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import mothbem as mb
from tests.cli_process import run_cli

EXAMPLE = Path(mb.__file__).parent / "reference" / "data" / "example"
MOTH, KIN = EXAMPLE / "moth.toml", EXAMPLE / "kinematics.toml"


def test_stability_json_csv_and_plot(tmp_path):
    out, fig = tmp_path / "modes.csv", tmp_path / "modes.png"
    p = run_cli(
        "stability",
        MOTH,
        "--kinematics",
        KIN,
        "--condition",
        "2",
        "--trim",
        "--json",
        "--out",
        out,
        "--plot",
        fig,
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    # the library on the same point: the file's moth and kinematics, trimmed at 2 m/s
    moth = mb.read_moth(MOTH)
    kin = mb.read_kinematics(KIN).kinematics
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mb.MothbemWarning)
        res = mb.trim(moth, kin, condition=2.0, body_drag=True, inertial=True, progress=False)
    s = mb.stability(moth, res)
    np.testing.assert_allclose(np.array(data["A"]), s.A, rtol=1e-9)
    assert data["equilibrium"] is True and data["inertia"]["estimated"] is True
    assert "each wing in its own airflow" in data["lateral"]["note"]
    assert data["states"] == ["u", "w", "q", "chi", "v", "p", "r", "roll"]
    back = pd.read_csv(out, comment="#")
    assert list(back["mode"]) == [m.name for m in s.modes]
    np.testing.assert_allclose(back["real_1_s"], [m.eigenvalue.real for m in s.modes], rtol=1e-12)
    assert fig.stat().st_size > 0


def test_stability_text_warns_off_equilibrium(tmp_path):
    p = run_cli("stability", MOTH, "--kinematics", KIN, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "NOT an equilibrium" in p.stdout and "X_u" in p.stdout
    assert "NotEquilibriumWarning" in p.stderr


def _hover_trim():
    """The library's trim of the CLI's hovering point (the files' moth and kinematics)."""
    moth = mb.read_moth(MOTH)
    kin = mb.read_kinematics(KIN).kinematics
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mb.MothbemWarning)
        res = mb.trim(moth, kin, condition=0.0, body_drag=True, inertial=True, progress=False)
    return moth, res


def test_simulate_writes_a_trajectory_that_reads_back(tmp_path):
    out, fig = tmp_path / "trajectory.csv", tmp_path / "response.png"
    p = run_cli(
        "simulate",
        MOTH,
        "--kinematics",
        KIN,
        "--condition",
        "0",
        "--trim",
        "--perturb",
        "u=0.05",
        "--wingbeats",
        "4",
        "--out",
        out,
        "--plot",
        fig,
        "--json",
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["status"] == "ok" and data["wingbeats"] == 4
    moth, res = _hover_trim()
    sim = mb.simulate(moth, res, wingbeats=4, perturbation={"u": 0.05})
    back = pd.read_csv(out, comment="#")
    np.testing.assert_allclose(back["t_s"], sim.t, rtol=1e-12)
    np.testing.assert_allclose(
        back[["u_m_s", "w_m_s", "q_rad_s", "chi_rad"]], sim.state, rtol=1e-9, atol=1e-12
    )
    np.testing.assert_allclose(data["wingbeat_mean"]["u"], sim.wingbeat_mean[:, 0], rtol=1e-9)
    assert fig.stat().st_size > 0


def test_simulate_six_dof_trajectory_reads_back(tmp_path):
    # a lateral perturbation on the command line flies all eight states; the CSV carries them
    # and the path's y, and reads back to the library's simulation of the same point
    out = tmp_path / "trajectory.csv"
    args = ("simulate", MOTH, "--kinematics", KIN, "--condition", "0", "--trim")
    p = run_cli(*args, "--perturb", "roll=0.01", "--wingbeats", "2", "--out", out, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    moth, res = _hover_trim()
    sim = mb.simulate(moth, res, wingbeats=2, perturbation={"roll": 0.01})
    back = pd.read_csv(out, comment="#")
    cols = ["u_m_s", "w_m_s", "q_rad_s", "chi_rad", "v_m_s", "p_rad_s", "r_rad_s", "roll_rad"]
    np.testing.assert_allclose(back[cols], sim.state, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(back["y_m"], sim.position[:, 1], rtol=1e-9, atol=1e-15)
    assert np.abs(sim.state[:, 7]).max() > 0.005  # it rolled


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("--perturb", "u"), "STATE=VALUE"),
        (("--perturb", "yaw=0.1"), "unknown state"),
        (("--condition", "fast"), "condition"),
        (("--wingbeats", "0"), "wingbeats"),
    ],
)
def test_simulate_bad_input_exits_2_and_writes_nothing(tmp_path, args, match):
    out = tmp_path / "trajectory.csv"
    p = run_cli("simulate", MOTH, "--kinematics", KIN, *args, "--out", out, cwd=tmp_path)
    assert p.returncode == 2 and match in p.stderr
    assert not out.exists()
