"""Shared trims of the report tests: one that trims, one that cannot (bounds a hair wide around
a start that is far from equilibrium, one start, a small budget)."""

from __future__ import annotations

import pytest

import mothbem as mb
from mothbem.reference.examples import example_kinematics, example_moth

FREE = ("n", "beta_r", "chi_mean", "beta_mean", "phi_mean", "phi_pp", "alpha_mean", "alpha_pp")
FREE += ("theta_mean", "theta_pp")


def tight_bounds(kin):
    def value(p):
        if p in ("n", "beta_r"):
            return getattr(kin, p)
        v, s = p.rsplit("_", 1)
        return kin.mean(v) if s == "mean" else kin.pp(v)

    b = {p: (value(p) - 1e-3, value(p) + 1e-3) for p in FREE}
    b["k_L"] = (0.99, 1.01)
    b["k_D"] = (0.99, 1.01)
    return b


@pytest.fixture(scope="session")
def moth():
    return example_moth()


@pytest.fixture(scope="session")
def kin():
    return example_kinematics()


@pytest.fixture(scope="session")
def failed_trim(moth, kin):
    r = mb.trim(
        moth, kin, bounds=tight_bounds(kin), max_starts=1, max_evaluations=20, progress=False
    )
    assert not r.trimmed
    return r


@pytest.fixture(scope="session")
def good_trim(moth, kin):
    r = mb.trim(moth, kin, n_zeros=1, progress=False)
    assert r.trimmed
    return r
