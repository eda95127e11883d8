"""ForceRecord: frames, one wing or both, units, resampling over whole wingstrokes, and the
checks that name the record and the field."""

from __future__ import annotations

import numpy as np
import pytest

import mothbem as mb
from mothbem.calibration import ForceRecord
from mothbem.conventions.frames import ry

T = 0.04


def wave(t):
    ph = 2 * np.pi * t / T
    f = np.stack([np.sin(ph), 0.1 * np.cos(ph), -1 - np.cos(2 * ph)], axis=1)
    m = np.stack([0.01 * np.sin(ph), 0.02 * np.cos(ph), 0.0 * ph], axis=1)
    return f, m


def test_body_frame_is_kept():
    t = np.arange(100) * T / 100
    f, m = wave(t)
    rec = ForceRecord(t, f, m, name="a")
    np.testing.assert_array_equal(rec.force, f)
    np.testing.assert_array_equal(rec.moment, m)


@pytest.mark.parametrize("stack", [False, True])
def test_rotated_frame_is_turned_into_body(stack):
    t = np.arange(100) * T / 100
    f, m = wave(t)
    r = ry(0.3) if not stack else ry(np.linspace(0, 1, 100))
    # the record in frame s: v_s = R^T v_b
    fs = np.einsum("...ji,...j->...i", np.broadcast_to(r, (100, 3, 3)), f)
    ms = np.einsum("...ji,...j->...i", np.broadcast_to(r, (100, 3, 3)), m)
    rec = ForceRecord(t, fs, ms, frame=r, name="rot")
    np.testing.assert_allclose(rec.force, f, atol=1e-14)
    np.testing.assert_allclose(rec.moment, m, atol=1e-14)


@pytest.mark.parametrize(
    "bad", [2 * np.eye(3), np.diag([1.0, -1.0, 1.0]), np.ones((3, 3)), np.eye(2)]
)
def test_a_frame_that_is_not_a_rotation_is_refused(bad):
    t = np.arange(10) * T / 10
    with pytest.raises(mb.InputError, match=r"record 'sensor'.*frame"):
        ForceRecord(t, np.zeros((10, 3)), frame=bad, name="sensor")


def test_one_wing_is_mirrored_as_the_model_mirrors():
    t = np.arange(50) * T / 50
    f, m = wave(t)
    right = ForceRecord(t, f, m, wings="right")
    np.testing.assert_allclose(right.force[:, [0, 2]], 2 * f[:, [0, 2]])
    np.testing.assert_allclose(right.force[:, 1], 0)
    np.testing.assert_allclose(right.moment[:, 1], 2 * m[:, 1])
    np.testing.assert_allclose(right.moment[:, [0, 2]], 0)
    p = np.diag([1.0, -1.0, 1.0])
    left = ForceRecord(t, f @ p, -(m @ p), wings="left")  # F_left = P F_right, M_left = -P M_right
    np.testing.assert_allclose(left.force, right.force)
    np.testing.assert_allclose(left.moment, right.moment)


def test_from_csv_reads_declared_units(tmp_path):
    t = np.arange(40) * T / 40
    f, m = wave(t)
    lines = ["# a comment", "t,Fx,Fy,Fz,Mx,My,Mz"]
    lines += [
        ",".join(repr(float(x)) for x in (1e3 * ti, *(1e3 * fi), *(1e6 * mi)))
        for ti, fi, mi in zip(t, f, m)
    ]
    p = tmp_path / "f.csv"
    p.write_text("\n".join(lines) + "\n")
    rec = ForceRecord.from_csv(p, units="mN", moment_units="mN mm", time_units="ms")
    np.testing.assert_allclose(rec.t, t)
    np.testing.assert_allclose(rec.force, f)
    np.testing.assert_allclose(rec.moment, m)
    assert rec.name == str(p)
    with pytest.raises(mb.InputError, match="moment_units"):
        ForceRecord.from_csv(p, units="mN")
    with pytest.raises(mb.InputError, match="units must be one of"):
        ForceRecord.from_csv(p, units="kg")


def test_resample_averages_whole_wingstrokes_periodically():
    t = np.arange(3 * 200) * T / 200 + 0.0013  # three wingstrokes, another time grid
    f, m = wave(t)
    rng = np.random.default_rng(0)
    rec = ForceRecord(t, f + 0.01 * rng.standard_normal(f.shape), m, name="three")
    tk = np.arange(64) * T / 64
    fk, mk = rec.resample(tk, T)
    want_f, want_m = wave(tk)
    np.testing.assert_allclose(fk, want_f, atol=0.02)
    np.testing.assert_allclose(mk, want_m, atol=1e-3)
    assert rec.check_period(T) == 3


def test_a_closed_record_with_both_ends_is_one_wingstroke():
    t = np.linspace(0, T, 101)
    f, m = wave(t)
    rec = ForceRecord(t, f, m)
    assert rec.check_period(T) == 1
    fk, _ = rec.resample(np.arange(32) * T / 32, T)
    np.testing.assert_allclose(fk, wave(np.arange(32) * T / 32)[0], atol=2e-3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"force": np.zeros((9, 3))}, r"record 'r'.*force has 9 rows"),
        ({"moment": np.zeros((11, 3))}, r"record 'r'.*moment has 11 rows"),
        ({"force": np.full((10, 3), np.nan)}, r"record 'r'.*force must be finite"),
        ({"t": np.r_[0, 2, 1, np.arange(3, 10)] * 1e-3}, r"record 'r'.*t must be strictly"),
        ({"wings": "middle"}, r"record 'r'.*wings"),
        ({"force": np.zeros((10, 2))}, r"record 'r'.*force must have shape"),
    ],
)
def test_bad_records_name_the_record_and_the_field(kwargs, match):
    args = {"t": np.arange(10) * 1e-3, "force": np.zeros((10, 3)), "name": "r"}
    args.update(kwargs)
    with pytest.raises(mb.InputError, match=match):
        ForceRecord(**args)


def test_a_record_not_covering_whole_wingstrokes_is_refused():
    t = np.arange(130) * T / 100  # 1.3 wingstrokes
    rec = ForceRecord(t, wave(t)[0], name="short")
    with pytest.raises(mb.InputError, match=r"record 'short'.*whole wingstrokes"):
        rec.resample(np.arange(10) * T / 10, T)


def test_a_period_that_does_not_match_is_refused():
    t = np.arange(100) * T / 100
    rec = ForceRecord(t, wave(t)[0], name="p", period=1.1 * T)
    with pytest.raises(mb.InputError, match=r"record 'p'.*period .* does not match"):
        rec.check_period(T)
