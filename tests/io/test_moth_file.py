"""Moth description files (issue 3): round trips, unit conversion, errors, atomic writes."""

from __future__ import annotations

import datetime as dt
import math
import os

import numpy as np
import pytest

from mothbem.geometry.morphology import Body, Moth, Wing
from mothbem.geometry.outline import Outline, geometry_from_outlines
from mothbem.io.moth_file import read_moth, read_moth_geometry, write_moth

MM = 1e-3


def rect(x0, x1, y0, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def awkward_moth():
    rng = np.random.default_rng(7)
    n = 37
    dr = rng.uniform(0.5, 1.5, n) * 1e-3 / 3  # unequal widths, no short decimals
    r = np.cumsum(dr) - dr / 2
    c = rng.uniform(0, 0.02, n) * math.pi
    c[0] = 0.0
    e = rng.uniform(-0.003, 0.008, n) / 7
    body = Body(
        mass=1.6e-3 / 3,
        wing_mass=math.e * 1e-5,
        length=0.0455 + 1e-17,
        hinge=(1 / 300, -math.pi / 1000),
    )
    meta = {
        "citation": "Aiello, Sikandar et al. 2021",
        "sources": ["a", "b"],
        "grade": {"R": "S", "n": 3},
        "measured": dt.date(2021, 5, 3),
        "ok": True,
    }
    return Moth(Wing(r, c, e, dr, name="random"), body, name="test moth", meta=meta)


def test_strips_round_trip_exactly(tmp_path):
    moth = awkward_moth()
    path = tmp_path / "moth.toml"
    write_moth(moth, path)
    back = read_moth(path)
    assert back.wing == moth.wing  # Wing.__eq__: exact array equality
    for key in ("r", "c", "e", "dr"):
        assert np.array_equal(getattr(back.wing, key), getattr(moth.wing, key))
    assert back.body == moth.body and back.name == moth.name and back.wing.name == "random"
    assert back.meta == moth.meta
    # and again: a second write gives the same file
    write_moth(back, tmp_path / "again.toml")
    assert (tmp_path / "again.toml").read_text() == path.read_text()


def test_outline_description_round_trips_the_strips(tmp_path):
    fore = Outline(np.array(rect(-8.3, 2.1, 0, 48.7)) / 10, (0, 0), (0, 4.87), unit="cm")
    t = np.linspace(0, 2 * np.pi, 97, endpoint=False)
    hind = Outline(
        np.column_stack([-6 + 9 * np.cos(t), 14 + 14.3 * np.sin(t)]),
        (-6, -0.3),
        (-6, 28.3),
        unit="mm",
        implicit_close=True,
    )
    geom = geometry_from_outlines(
        fore, hind, family="silkmoth", hind_angle=0.37, body_axis=(1.0, 0.0), n_strips=150
    )
    moth = Moth(geom.wing, Body(2e-3, 6e-5, 0.04, (0.002, -0.001)), name="outlined")
    path = tmp_path / "outlined.toml"
    write_moth(moth, path, geometry=geom)
    text = path.read_text()
    assert "[wing.fore]" in text and "[wing.strips]" not in text
    back, g2 = read_moth_geometry(path)
    assert back.wing == moth.wing and back.wing.n_strips == 150
    assert g2 is not None and g2.family == "silkmoth"
    assert g2.hind_angle == pytest.approx(0.37, rel=1e-12)
    assert np.array_equal(g2.outlines[0].xy, fore.xy)
    other = geometry_from_outlines(fore, hind, family="hawkmoth", body_axis=(1.0, 0.0))
    with pytest.raises(ValueError, match="not moth.wing"):
        write_moth(moth, tmp_path / "x.toml", geometry=other)
    assert not (tmp_path / "x.toml").exists()


def test_single_outline_round_trip(tmp_path):
    from mothbem.geometry.outline import geometry_from_outline

    t = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    turn = np.array([[np.cos(0.8), -np.sin(0.8)], [np.sin(0.8), np.cos(0.8)]])
    xy = np.column_stack([2 * np.cos(t) - 0.5, 20 + 20 * np.sin(t)]) @ turn.T
    o = Outline(xy, turn @ [1.0, 0.0], turn @ [1.0, 40.0], unit="mm", name="one")
    geom = geometry_from_outline(o, n_strips=64, flip=True)
    moth = Moth(geom.wing, Body(1e-3, 2e-5, 0.03))
    write_moth(moth, tmp_path / "one.toml", geometry=geom)
    assert read_moth(tmp_path / "one.toml").wing == moth.wing


def test_hand_written_file_in_mm_g_deg_with_a_csv(tmp_path):
    (tmp_path / "hind.csv").write_text(
        "# unit: cm\n# hinge: 0, 0\n# tip: 0, 3\nx,y\n"
        + "".join(f"{x},{y}\n" for x, y in rect(-2, 0.1, 0, 3))
    )
    path = tmp_path / "ms.toml"
    path.write_text(f"""
name = "Manduca sexta, illustrative"
[units]
length = "mm"
mass = "g"
angle = "deg"
[body]
mass = 1.6
wing_mass = 0.05
length = 45.5
hinge = [3, -1]
[wing]
family = "silkmoth"
hind_angle = 30
body_axis = [1, 0]
n_strips = 100
[wing.fore]
xy = {rect(-8, 2, 0, 50)}
hinge = [0, 0]
tip = [0, 50]
[wing.hind]
csv = "hind.csv"
[meta]
source = "Palaoro et al. (body length); outline made up"
""")
    with pytest.warns(UserWarning, match=r"ms\.toml: wing: .*behind the hinge line"):
        moth, geom = read_moth_geometry(path)
    assert moth.body.mass == pytest.approx(1.6e-3, rel=1e-12)
    assert moth.body.wing_mass == pytest.approx(5e-5, rel=1e-12)
    assert moth.body.length == pytest.approx(45.5e-3, rel=1e-12)
    assert moth.body.hinge == pytest.approx((3e-3, -1e-3), rel=1e-12)
    assert geom.hind_angle == pytest.approx(math.radians(30), rel=1e-12)
    assert geom.hind.area == pytest.approx(21 * 30 * MM**2, rel=1e-12)  # cm -> m
    assert moth.wing.length == pytest.approx(50 * MM, rel=1e-12)
    assert moth.meta["source"].startswith("Palaoro")
    assert moth.name == "Manduca sexta, illustrative"


def test_hand_written_strips_in_mm(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("""
[units]
length = "mm"
mass = "mg"
[body]
mass = 1600
wing_mass = 50
length = 45
hinge = [0, 0]
[wing.strips]
r = [5, 15, 25, 35, 45]
c = [10, 18, 20, 15, 6]
e = [2, 4, 5, 4, 1.5]
""")
    moth = read_moth(path)
    np.testing.assert_allclose(moth.wing.r, np.array([5, 15, 25, 35, 45]) * MM, rtol=1e-12)
    assert moth.wing.area == pytest.approx(69 * 10 * MM**2, rel=1e-12)
    assert moth.body.mass == pytest.approx(1.6e-3, rel=1e-12)


BASE = """
[units]
length = "mm"
mass = "g"
[body]
mass = 1.6
wing_mass = 0.05
length = 45
hinge = [0, 0]
[wing.strips]
r = [5, 15]
c = [10, 8]
e = [2, 2]
"""


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda t: t.replace('mass = "g"\n', ""), r"units\.mass: missing"),
        (lambda t: t.replace('length = "mm"\n', ""), r"units\.length: missing"),
        (lambda t: t.replace('"g"', '"lb"'), r"units\.mass: unknown value 'lb'"),
        (lambda t: t.replace('"mm"', '"inch"'), r"units\.length: unknown length unit 'inch'"),
        (lambda t: t.replace("mass = 1.6\n", ""), r"body\.mass: missing key"),
        (lambda t: t.replace("mass = 1.6", 'mass = "heavy"'), r"body\.mass: must be a number"),
        (lambda t: t.replace("mass = 1.6", "mass = -1.6"), r"body\.mass: .*must be > 0"),
        (lambda t: t.replace("mass = 1.6", "mas = 1.6"), r"body\.mas: unknown key"),
        (lambda t: t.replace("wing_mass = 0.05", "wing_mass = 1.0"), r"body: body mass"),
        (
            lambda t: t.replace("hinge = [0, 0]", "hinge = [0]"),
            r"body\.hinge: must have shape \(2\)",
        ),
        (lambda t: t.replace("c = [10, 8]", "c = [10, -8]"), r"wing\.strips: c must be >= 0"),
        (lambda t: t.replace("r = [5, 15]", "r = [15, 5]"), r"wing\.strips: r must increase"),
        (lambda t: t.replace("e = [2, 2]", ""), r"wing\.strips\.e: missing key"),
        (lambda t: t.replace("[wing.strips]", "[wing.strip]"), r"wing: missing the wing"),
        (lambda t: t + "[wing.fore]\nxy = [[0, 0], [1, 0], [0, 1]]\n", r"wing: give either"),
        (lambda t: t.replace("[units]", "[unit]"), r"unit: unknown key"),
        (lambda t: t.replace("[units]", "version = 2\n[units]"), r"version: .*version 1"),
        (lambda t: t.replace("mass = 1.6", "mass = 1.6 g"), r"not valid TOML"),
    ],
)
def test_bad_files_name_the_file_and_key(tmp_path, edit, match):
    path = tmp_path / "bad_moth.toml"
    path.write_text(edit(BASE))
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(ValueError, match=match) as err:
        read_moth(path)
    assert str(err.value).startswith(str(path))
    assert sorted(os.listdir(tmp_path)) == before  # reading writes nothing


OUTLINED = """
[units]
length = "mm"
mass = "g"
[body]
mass = 1.6
wing_mass = 0.05
length = 45
hinge = [0, 0]
[wing]
family = "hawkmoth"
[wing.fore]
xy = [[-8, 0], [2, 0], [2, 50], [-8, 50]]
hinge = [0, 0]
tip = [0, 50]
"""


@pytest.mark.parametrize(
    "edit, match",
    [
        (
            lambda t: t.replace(
                "[[-8, 0], [2, 0], [2, 50], [-8, 50]]", "[[0, 0], [2, 50], [2, 0], [0, 50]]"
            ),
            r"wing\.fore: outline is not a simple polygon",
        ),
        (lambda t: t.replace("tip = [0, 50]", "tip = [0, 5000]"), r"wing\.fore: tip .* outside"),
        (lambda t: t.replace("tip = [0, 50]\n", ""), r"wing\.fore\.tip: missing key"),
        (lambda t: t.replace('"hawkmoth"', '"butterfly"'), r"wing\.family: unknown value"),
        (lambda t: t.replace('family = "hawkmoth"', "hind_angle = 10"), r"units\.angle: missing"),
        (lambda t: t.replace('family = "hawkmoth"', "n_strips = 0"), r"wing\.n_strips: must be"),
        (
            lambda t: t.replace("xy = [[-8, 0], [2, 0], [2, 50], [-8, 50]]", 'csv = "nope.csv"'),
            r"wing\.fore\.csv: .*nope\.csv: cannot read",
        ),
        (
            lambda t: (
                t + "[wing.hind]\nxy = [[0, -40], [10, -40], [10, -30], [0, -30]]\n"
                "hinge = [50, 50]\ntip = [10, -40]\n"
            ),
            r"wing\.hind: hinge .* outside",
        ),
    ],
)
def test_bad_outline_files(tmp_path, edit, match):
    path = tmp_path / "bad_outline.toml"
    path.write_text(edit(OUTLINED))
    with pytest.raises(ValueError, match=match) as err:
        read_moth(path)
    assert str(err.value).startswith(str(path))


def test_fore_and_hind_that_do_not_touch_in_a_file(tmp_path):
    path = tmp_path / "apart.toml"
    path.write_text(
        OUTLINED.replace('family = "hawkmoth"', 'hinges = "anatomical"\nbody_axis = [1, 0]')
        + "[wing.hind]\nxy = [[-70, -10], [-60, -10], [-60, 30], [-70, 30]]\n"
        "hinge = [-70, 0]\ntip = [-70, 30]\n"
    )
    with pytest.raises(ValueError, match=r"apart\.toml: wing: .*do not touch"):
        read_moth(path)


def test_write_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "moth.toml"
    good = awkward_moth()
    write_moth(good, path)
    original = path.read_bytes()
    bad = good.replace(meta={"notes": {"missing": None}})
    with pytest.raises(ValueError, match=r"meta\.notes\.missing: cannot be written"):
        write_moth(bad, path)
    assert path.read_bytes() == original
    assert sorted(os.listdir(tmp_path)) == ["moth.toml"]

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_moth(good.replace(name="changed"), path)
    assert path.read_bytes() == original
    assert sorted(os.listdir(tmp_path)) == ["moth.toml"]  # temp file removed
