"""Sizes above the stated limits are refused before any allocation, on both sides of the
boundary, and a Rust panic reaches Python as a RuntimeError with its message.

The huge sizes run in a subprocess: if a check regresses, the 80 GB allocation aborts that
process, not the test run.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import mothbem as mb
from mothbem import _core
from mothbem.model import evaluation
from tests.model.helpers import kernel_model

COEFFS = {v: 0.0 for v in mb.VARIABLES}
COEFFS.update(alpha=1.2, phi=[0.3, 1.0, 0, 0, 0, 0, 0], u=1.0)


def small_moth(n_strips: int = 10) -> mb.Moth:
    return mb.Moth(
        wing=mb.Wing.rectangle(0.05, 0.02, n_strips=n_strips),
        body=mb.Body(mass=1e-3, wing_mass=2e-5, length=0.04),
    )


KIN = mb.Kinematics(n=25.0, beta_r=0.0, coeffs=COEFFS)


_PRELUDE = """
import numpy as np
import mothbem as mb
from mothbem import _core
from mothbem.model.kernel import kernel_model as _kernel_model
m = mb.Moth(
    wing=mb.Wing.rectangle(0.05, 0.02, n_strips=10),
    body=mb.Body(mass=1e-3, wing_mass=2e-5, length=0.04),
)
k = mb.example_kinematics()
model = _kernel_model(m, None, None, None)[1]
coeffs = np.ascontiguousarray(k.as_array())
"""


def run_isolated(*codes: str) -> list[str]:
    """Run each snippet (with mb, _core, m, k, model, coeffs defined) in one fresh interpreter;
    one line per snippet: the exception it raised as ``Type: message``, or ``ok``."""
    script = _PRELUDE
    for code in codes:
        script += "try:\n" + textwrap.indent(textwrap.dedent(code), "    ") + "\n"
        script += "    print('ok')\n"
        script += "except BaseException as exc:\n"
        script += "    print(type(exc).__name__ + ':', str(exc).replace(chr(10), ' '))\n"
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout.strip().splitlines()


def test_the_stated_limits() -> None:
    assert (_core.MAX_SAMPLES, _core.MAX_STRIPS) == (1_000_000, 100_000)
    assert (_core.MAX_BATCH, _core.MAX_STRIP_SAMPLES) == (1_000_000, 10_000_000)
    # Python reads them from the kernel: one definition.
    assert evaluation.MAX_SAMPLES is _core.MAX_SAMPLES
    assert mb.model.evaluation.MAX_STRIP_SAMPLES == 10**7


SIZES = ["10**10", "2**63", "2**64", "1_000_001"]


def test_python_refuses_n_samples_above_the_limit() -> None:
    calls = [
        "mb.evaluate(m, k, n_samples={n})",
        "mb.evaluate_batch(m, [k], n_samples={n})",
        "mb.strip_forces(m, k, n_samples={n})",
    ]
    cases = [(c.format(n=n), eval(n)) for c in calls for n in SIZES]
    out = run_isolated(*(code for code, _ in cases))
    assert out == [f"InputError: n_samples must be <= 1000000, got {n}" for _, n in cases]


def test_the_kernel_refuses_n_samples_above_the_limit() -> None:
    """Bypassing the Python checks: the kernel's own (InputError, never an abort or a panic)."""
    calls = [
        "_core.sample_fourier(coeffs, 25.0, 0.0, {n})",
        "_core.evaluate_fourier(model, coeffs, 25.0, 0.0, 1.0, 1.0, {n})",
        "_core.evaluate_batch(model, coeffs[None], np.full(1, 25.0), np.zeros(1), np.ones(1),"
        " np.ones(1), {n}, True)",
    ]
    cases = [(c.format(n=n), eval(n)) for c in calls for n in SIZES]
    cases = [(code, n) for code, n in cases if n < 2**64]  # 2**64 is not a usize: OverflowError
    out = run_isolated(*(code for code, _ in cases))
    assert out == [f"InputError: n_samples must be <= 1000000, got {n}" for _, n in cases]


def test_sampled_states_above_the_limit() -> None:
    states = np.zeros((7, 3, 1_000_001))
    [out] = run_isolated(
        "states = np.zeros((7, 3, 1_000_001))\n"
        "_core.evaluate_states(model, states, 0.04, 0.0, 1.0, 1.0)"
    )
    assert out == "InputError: n_samples must be <= 1000000, got 1000001"
    t = np.arange(1_000_001) * 0.04 / 1_000_001
    sk = mb.SampledKinematics(
        t,
        0.04,
        0.0,
        {v: (states[i, 0], states[i, 1], states[i, 2]) for i, v in enumerate(mb.VARIABLES)},
    )
    with pytest.raises(mb.InputError, match=r"n_samples must be <= 1000000, got 1000001"):
        mb.evaluate(small_moth(), sk)


def test_strips_above_the_limit() -> None:
    n = 100_001
    r = (np.arange(n) + 0.5) * (0.05 / n)
    wing = mb.Wing(r, np.full(n, 0.02), np.full(n, 0.005))
    moth = mb.Moth(wing=wing, body=small_moth().body)
    with pytest.raises(mb.InputError, match=r"n_strips must be <= 100000, got 100001"):
        mb.evaluate(moth, KIN, n_samples=4)
    with pytest.raises(mb.InputError, match=r"n_strips must be <= 100000"):
        mb.evaluate_batch(moth, [KIN], n_samples=4)
    # The kernel's own check, bypassing Python's (the table itself may be that large).
    table = moth.wing.strip_table
    assert table.n_strips == 100_001
    with pytest.raises(ValueError, match=r"100001 strips; at most 100000"):
        kernel_model(table)


def test_batch_above_the_limit() -> None:
    with pytest.raises(mb.InputError, match=r"len\(kinematics\) must be <= 1000000, got 1000001"):
        mb.evaluate_batch(small_moth(), [KIN] * 1_000_001, n_samples=4)


def test_strip_forces_bound_samples_times_strips() -> None:
    moth = small_moth(10)  # 10 strips: 10**6 samples is exactly the limit of 10**7
    with pytest.raises(mb.InputError, match=r"got 1000000 x 11 = 11000000"):
        mb.strip_forces(small_moth(11), KIN, n_samples=1_000_000)
    sf = mb.strip_forces(moth, KIN, n_samples=8)
    assert sf.lift.shape == (8, 10, 3)
    [out] = run_isolated(
        "states = _core.sample_fourier(coeffs, 25.0, 0.0, 1_000_000)\n"
        "_core.strip_forces(_kernel_model(mb.Moth(wing=mb.Wing.rectangle(0.05, 0.02, n_strips=11),"
        " body=m.body), None, None, None)[1], states, 0.04, 0.0, 1.0, 1.0)"
    )
    assert out.startswith("InputError: per-strip forces for n_samples=1000000 x n_strips=11")


def test_a_panic_becomes_an_internal_error() -> None:
    """mothbem.exceptions.InternalError: a MothbemError and a RuntimeError."""
    with pytest.raises(
        mb.exceptions.InternalError, match=r"a Rust panic\): boom 42; please report"
    ):
        _core._panic_for_test("boom 42")
    assert issubclass(mb.exceptions.InternalError, (RuntimeError, mb.MothbemError))
    [out] = run_isolated("_core._panic_for_test('x')")
    assert out.startswith("InternalError: internal error in the mothbem kernel")


def test_rectangle_refuses_strips_above_the_limit_before_allocating() -> None:
    [out] = run_isolated("mb.Wing.rectangle(0.05, 0.01, n_strips=10**8)")
    assert out == "InputError: n_strips must be <= 100000, got 100000000"
    assert mb.Wing.rectangle(0.05, 0.01, n_strips=100_000).n_strips == 100_000
    for bad in (0, -3, 2.5, True):
        with pytest.raises(mb.InputError, match=r"n_strips must be"):
            mb.Wing.rectangle(0.05, 0.01, n_strips=bad)
