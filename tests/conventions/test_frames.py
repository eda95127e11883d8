"""Frame conventions (docs/model.md section 1), property-based, and the same on both sides of the
language boundary."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mothbem import _core
from mothbem.conventions import frames

ang = st.floats(-7.0, 7.0)


@settings(max_examples=60, deadline=None)
@given(a=ang, b=ang)
def test_rotations_are_proper_and_compose(a: float, b: float) -> None:
    for f in (frames.rx, frames.ry, frames.rz):
        r = f(a)
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == np.float64(1.0) or abs(np.linalg.det(r) - 1) < 1e-12
        np.testing.assert_allclose(f(a) @ f(b), f(a + b), atol=1e-12)
        np.testing.assert_allclose(f(a).T, f(-a), atol=1e-12)


def test_standard_active_matrices() -> None:
    """Rx, Ry, Rz as docs/model.md writes them, at 90 degrees."""
    h = np.pi / 2
    np.testing.assert_allclose(frames.rx(h), [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(frames.ry(h), [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(frames.rz(h), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)


@settings(max_examples=60, deadline=None)
@given(br=ang, b=ang, p=ang, t=ang)
def test_wing_frame_on_both_sides(br: float, b: float, p: float, t: float) -> None:
    """R_w^b maps y_w to the tip direction; Python and Rust give the same matrix."""
    r = frames.r_wb(br, b, p, t)
    np.testing.assert_allclose(
        r @ [0, 1, 0], frames.r_sb(br, b) @ frames.tip_direction_s(p, t), atol=1e-12
    )
    np.testing.assert_allclose(_core.rotation_wb(br, b, p, t), r, atol=1e-13)
    v = np.array([0.3, -1.2, 2.5])
    np.testing.assert_allclose(r @ (r.T @ v), v, atol=1e-12)


def test_downstroke_direction_and_body_angle() -> None:
    """x_s = (cos beta, 0, sin beta) in b (z down): the downstroke runs forward and down;
    chi > 0 raises the head (x_l has negative z in b)."""
    beta = 0.4
    np.testing.assert_allclose(
        frames.r_sb(0.0, beta) @ [1, 0, 0], [np.cos(beta), 0, np.sin(beta)], atol=1e-15
    )
    xl = frames.r_lb(0.3) @ [1, 0, 0]
    assert xl[2] < 0 < xl[0]


def test_mirror_of_a_moment_is_minus_p() -> None:
    """(P p) x (P f) = -P (p x f): the left wing's moment from the right's."""
    rng = np.random.default_rng(0)
    p, f = rng.normal(size=3), rng.normal(size=3)
    P = frames.MIRROR
    np.testing.assert_allclose(np.cross(P @ p, P @ f), -P @ np.cross(p, f), atol=1e-14)


def test_vectorised_shapes() -> None:
    a = np.linspace(0, 1, 5)
    assert frames.r_wb(0.1, a, a, a).shape == (5, 3, 3)
    np.testing.assert_allclose(frames.r_wb(0.1, a, a, a)[2], frames.r_wb(0.1, a[2], a[2], a[2]))


def test_stack_rotation_helpers() -> None:
    """rotate / rotate_back apply each matrix of a stack (and its transpose) to its vector,
    against an explicit loop; r_ws is R_w^b with the stroke plane at the body's axes (Rust)."""
    rng = np.random.default_rng(7)
    a = rng.uniform(-3, 3, size=(4, 5))
    rot = frames.r_wb(0.2, a, 0.5 * a, -a)
    v = rng.normal(size=(4, 5, 3))
    fwd, back = frames.rotate(rot, v), frames.rotate_back(rot, v)
    for i in range(4):
        for j in range(5):
            np.testing.assert_allclose(fwd[i, j], rot[i, j] @ v[i, j], atol=1e-14)
            np.testing.assert_allclose(back[i, j], rot[i, j].T @ v[i, j], atol=1e-14)
    np.testing.assert_allclose(
        frames.rotate(rot[0, 0], [1.0, 2.0, 3.0]), rot[0, 0] @ [1.0, 2.0, 3.0], atol=1e-14
    )
    np.testing.assert_allclose(
        frames.r_ws(0.7, -0.4), _core.rotation_wb(0.0, 0.0, 0.7, -0.4), atol=1e-14
    )
