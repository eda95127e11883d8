"""The coefficient sets and the term decomposition against the numpy oracle.

:func:`mothbem.term_forces` (the kernel's per-term strip sums) is compared term by term with
:func:`reference_model.reference_terms` (literal angles, per-strip forces, chordwise quadrature
of the rotational damping) on random moths and kinematics, and :func:`mothbem.evaluate` with
random coefficient sets with the oracle's terms weighted by the set's values.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.oracle import reference_model as rm
from tests.oracle.test_agreement import (
    N_SAMPLES,
    OPTION_COMBOS,
    SETTINGS,
    _f,
    build_moth,
    cases,
    check_array,
)

mb = pytest.importorskip("mothbem")


def _states(case):
    states = rm.fourier_states(case["coeffs"], case["n"], N_SAMPLES)
    return states, 1.0 / case["n"]


def _sampled(states, period, beta_r):
    t = np.arange(N_SAMPLES) * period / N_SAMPLES
    return mb.SampledKinematics(t, period, beta_r, {k: tuple(v) for k, v in states.items()})


def _oracle_terms(case, states, opts, lift_w, drag_w):
    m = case["moth"]
    r, c, e, dr = m["wing"]
    return rm.reference_terms(
        r,
        c,
        e,
        dr,
        hinge_xz=m["hinge_xz"],
        states=states,
        beta_r=case["beta_r"],
        lift_w=lift_w,
        drag_w=drag_w,
        k_L=case["k_L"],
        k_D=case["k_D"],
        **opts,
    )


@SETTINGS
@given(
    case=cases(),
    opts=st.sampled_from(OPTION_COMBOS),
    lift_w=st.sampled_from([2.0, 2.13]) | _f(0.5, 4.0),
    drag_w=st.sampled_from([2.0, 2.04]) | _f(0.5, 4.0),
)
def test_term_forces_match_the_oracle(case, opts, lift_w, drag_w):
    states, period = _states(case)
    kin = _sampled(states, period, case["beta_r"])
    aero = mb.Aerodynamics(
        lift=mb.model.Polar(w=lift_w, sin_w=1.0), drag=mb.model.Polar(w=drag_w, cos_w=1.0)
    )
    got = mb.term_forces(
        build_moth(case["moth"]),
        kin,
        aerodynamics=aero,
        k_L=case["k_L"],
        k_D=case["k_D"],
        options=mb.ModelOptions(**opts),
    )
    ref = _oracle_terms(case, states, opts, lift_w, drag_w)
    assert set(got.names) == set(ref)
    scale_f = max(np.abs(ref[k][0]).max() for k in ref)
    scale_m = max(np.abs(ref[k][1]).max() for k in ref)
    for i, name in enumerate(got.names):
        check_array(f"term {name} force", got.force[i], ref[name][0], scale=scale_f)
        check_array(f"term {name} moment", got.moment[i], ref[name][1], scale=scale_m)


@st.composite
def coefficient_sets(draw):
    def polar():
        return mb.model.Polar(
            **{k: draw(_f(-2.0, 2.0)) for k in mb.model.BASIS}, w=draw(_f(0.5, 4.0))
        )

    return mb.Aerodynamics(
        lift=polar(),
        drag=polar(),
        rotational=draw(_f(0.0, 2.0)),
        added_mass_translational=draw(_f(0.0, 2.0)),
        added_mass_pitch=draw(_f(0.0, 2.0)),
        rotational_drag=draw(_f(0.0, 5.0)),
    )


@SETTINGS
@given(
    case=cases(),
    opts=st.sampled_from(OPTION_COMBOS),
    aero=coefficient_sets() | st.just(mb.Aerodynamics.dickinson_1999()),
)
def test_evaluate_with_a_coefficient_set_matches_the_weighted_oracle_terms(case, opts, aero):
    states, period = _states(case)
    kin = mb.Kinematics(n=case["n"], beta_r=case["beta_r"], coeffs=case["coeffs"])
    res = mb.evaluate(
        build_moth(case["moth"]),
        kin,
        case["k_L"],
        case["k_D"],
        n_samples=N_SAMPLES,
        aerodynamics=aero,
        options=mb.ModelOptions(**opts),
    )
    ref = _oracle_terms(case, states, opts, aero.lift.w, aero.drag.w)
    values = aero.coefficients()
    force = sum(values[k] * ref[k][0] for k in ref)
    moment = sum(values[k] * ref[k][1] for k in ref)
    check_array("coefficient set force", res.force, force)
    check_array("coefficient set moment", res.moment, moment)
