"""The trim's residual map and Jacobian held in the kernel (``Problem.held``, issue 21 point 4)
against the Python path they replace in the solves: the residuals of ``PreparedModel.means``
through ``Problem.evaluate``, and the residuals' Jacobian composed here from
``PreparedModel.jacobian`` (the kernel's forward mode along the same directions)."""

from __future__ import annotations

import numpy as np
import pytest

import mothbem as mb
from mothbem import _core
from mothbem.equilibrium.bounds import INDEX, resolve_space
from mothbem.equilibrium.problem import Problem

MOTH = mb.example_moth(n_strips=30)
KIN = mb.example_kinematics().with_forward_speed(1.2)
CASES = [(None, False, False), (["k_D", "theta_pp", "n"], True, False), ([], True, True)]


def _problem(fixed, body_drag, inertial):
    space = resolve_space(KIN, bounds=None, fixed=fixed, k_L=0.9, k_D=1.2, clip_start=False)
    return Problem(
        MOTH, KIN, space, n_samples=96, jacobian_samples=48, body_drag=body_drag,
        inertial=inertial,
    )  # fmt: skip


@pytest.mark.parametrize(("fixed", "body_drag", "inertial"), CASES)
def test_held_residuals_are_the_python_paths(fixed, body_drag, inertial):
    prob = _problem(fixed, body_drag, inertial)
    X = np.random.default_rng(8).uniform(0.05, 0.95, (6, prob.space.size))
    got = prob.held.residuals(np.ascontiguousarray(X))
    want = prob.evaluate(prob.space.full(X))
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(prob.residuals(X), want, rtol=1e-14, atol=1e-16)
    assert prob.monitor.evaluations == 6 and prob.monitor.calls == 1


@pytest.mark.parametrize(("fixed", "body_drag", "inertial"), CASES)
def test_held_jacobian_is_prepared_models(fixed, body_drag, inertial):
    prob = _problem(fixed, body_drag, inertial)
    w, r2, width = prob.weight, MOTH.wing.r2, prob.space.width
    for x in np.random.default_rng(9).uniform(0.1, 0.9, (3, prob.space.size)):
        p = prob.space.full(x[None])
        jac = prob.kernel.jacobian(
            prob.tables(p)[0], p[0, 0], p[0, 1], prob.directions, k_L=p[0, INDEX["k_L"]],
            k_D=p[0, INDEX["k_D"]], n_samples=48, with_power=False,
        )  # fmt: skip
        out = dict(zip(jac["outputs"], jac["jacobian"]))
        want = np.array([out["F_x"] / w, out["F_z"] / w, out["M_y"] / (w * r2)])
        if body_drag:
            want[:2] += np.array([out["F_body_x"], out["F_body_z"]]) / w
        if inertial:
            want[:2] += np.array([out["F_inertial_x"], out["F_inertial_z"]]) / w
        want *= width[None, :]
        got = prob.jacobian(x)
        assert got is not None
        for row_got, row_want in zip(got, want):
            scale = np.abs(row_want).max()
            np.testing.assert_allclose(row_got, row_want, rtol=1e-13, atol=1e-14 * scale)


def test_held_problem_refuses_bad_input_by_name():
    prob = _problem(None, False, False)
    with pytest.raises(mb.InputError, match=r"x must have shape \(B, 12\)"):
        prob.held.residuals(np.zeros((2, 5)))
    with pytest.raises(mb.InputError, match="x must have 12 entries"):
        prob.held.jacobian(np.zeros(5))
    d = prob.directions
    args = [prob.kernel.model, np.ascontiguousarray(prob.table0), prob.pp0, [2, 4, 6, 8, 10],
            [3, 5, 7, 9, 11], [0, 1, 12, 13], prob.space.start, list(prob.space.free),
            prob.space.lo, prob.space.hi, prob.weight, prob.r2, False, False, 64, 64,
            d["dcoeffs"][:3], d["dn"], d["dbeta_r"], d["dk_L"], d["dk_D"]]  # fmt: skip
    with pytest.raises(mb.InputError, match=r"dcoeffs must have shape \(12, 7, 7\)"):
        _core.TrimProblem(*args)
    args[16] = d["dcoeffs"]
    args[10] = -1.0
    with pytest.raises(mb.InputError, match="weight"):
        _core.TrimProblem(*args)
    with pytest.raises(mb.InputError, match="jacobian_samples must be <="):
        space = resolve_space(KIN, bounds=None, fixed=None, k_L=1.0, k_D=1.0, clip_start=False)
        Problem(MOTH, KIN, space, jacobian_samples=mb.model.evaluation.MAX_SAMPLES + 1)


@pytest.mark.parametrize(("fixed", "body_drag", "inertial"), CASES)
def test_one_point_on_the_kernels_pool_is_the_calling_threads(fixed, body_drag, inertial):
    # the samples' two parts side by side give what they give one after the other, and the
    # Python path's residuals (independent: PreparedModel.means through Problem.evaluate)
    prob = _problem(fixed, body_drag, inertial)
    for x in np.random.default_rng(10).uniform(0.1, 0.9, (3, prob.space.size)):
        x2 = np.ascontiguousarray(x[None])
        serial, par = prob.held.residuals(x2, False), prob.held.residuals(x2, True)
        np.testing.assert_allclose(par, serial, rtol=1e-15, atol=1e-18)
        np.testing.assert_allclose(par, prob.evaluate(prob.space.full(x2)), rtol=1e-14, atol=1e-16)
        (js, ok_s), (jp, ok_p) = prob.held.jacobian(x, False), prob.held.jacobian(x, True)
        assert ok_s and ok_p
        np.testing.assert_allclose(jp, js, rtol=1e-15, atol=1e-18)


def test_a_one_worker_trim_uses_the_pool_only_on_the_main_thread():
    import threading

    kw = dict(n_zeros=2, seed=3, n_samples=96, progress=False, n_workers=1)
    seen: dict[str, bool] = {}
    real = Problem.jacobian

    def spy(self, x):
        seen[threading.current_thread().name] = self.kernel_parallel
        return real(self, x)

    Problem.jacobian = spy  # type: ignore[method-assign]
    try:
        here = mb.trim(MOTH, KIN, **kw)
        box: dict[str, object] = {}
        t = threading.Thread(target=lambda: box.update(r=mb.trim(MOTH, KIN, **kw)), name="other")
        t.start()
        t.join()
    finally:
        Problem.jacobian = real  # type: ignore[method-assign]
    assert seen == {"MainThread": True, "other": False}
    there = box["r"]
    assert here.evaluations == there.evaluations and len(here.zeros) == len(there.zeros)
    np.testing.assert_allclose(here.best.residuals, there.best.residuals, rtol=1e-13, atol=1e-15)
