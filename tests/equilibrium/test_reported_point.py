"""The trim reports each solve's best point at the residuals the solve evaluated there (no
re-evaluation): they are a fresh evaluation's, through the search's own kernel call and through
mb.evaluate of the reported kinematics."""

from __future__ import annotations

import numpy as np
import pytest

import mothbem as mb
from mothbem.equilibrium.bounds import resolve_space
from mothbem.equilibrium.problem import PENALTY, Problem

MOTH = mb.example_moth(n_strips=40)
KIN = mb.example_kinematics()


@pytest.mark.parametrize(("jacobian", "body_drag"), [("exact", False), ("forward", True)])
def test_reported_zeros_are_fresh_evaluations(jacobian, body_drag):
    res = mb.trim(
        MOTH, KIN, n_zeros=3, seed=1, n_samples=128, progress=False, n_workers=1,
        body_drag=body_drag, solver={"jacobian": jacobian},
    )  # fmt: skip
    assert res.trimmed and len(res.zeros) == 3
    space = resolve_space(KIN, bounds=None, fixed=None, k_L=1.0, k_D=1.0, clip_start=False)
    prob = Problem(MOTH, KIN, space, n_samples=128, body_drag=body_drag)
    for z in res.zeros:
        p = np.array([[z.params[name] for name in mb.equilibrium.bounds.PARAMETERS]])
        fresh = prob.residuals_full(p)[0]
        np.testing.assert_allclose(z.residuals, fresh, rtol=1e-14, atol=1e-16)
        ev = mb.evaluate(MOTH, z.kinematics, k_L=z.k_L, k_D=z.k_D, n_samples=128)
        want = np.array(ev.residuals)
        if body_drag:
            want[:2] += np.mean(ev.body_drag, axis=0)[[0, 2]] / ev.weight
        np.testing.assert_allclose(z.residuals, want, rtol=0, atol=1e-13)
        assert np.max(np.abs(z.residuals)) <= 1e-5 and z.zero


def test_a_point_without_finite_residuals_is_evaluated_again():
    space = resolve_space(KIN, bounds=None, fixed=None, k_L=1.0, k_D=1.0, clip_start=False)
    prob = Problem(MOTH, KIN, space, n_samples=64)
    x = space.normalise(space.start)
    want = prob.residuals(x[None])[0]
    before = prob.monitor.evaluations
    for given in (np.full(3, PENALTY), np.full(3, np.inf), None):
        got = prob.solution(x, tol=1e-6, residuals=given)
        np.testing.assert_allclose(got.residuals, want, rtol=1e-14, atol=1e-16)
    assert prob.monitor.evaluations == before + 3  # each one evaluated (and counted)
    kept = prob.solution(x, tol=1e-6, residuals=want)  # given: used, nothing evaluated
    assert prob.monitor.evaluations == before + 3
    np.testing.assert_allclose(kept.residuals, want, rtol=1e-15, atol=0)
