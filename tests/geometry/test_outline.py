"""Outlines -> combined wing -> strips -> morphometrics (issue 3), against independent numbers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from mothbem.geometry.measures import MORPHOMETRIC_UNITS, morphometrics
from mothbem.geometry.morphology import Body, Moth, Wing
from mothbem.geometry.outline import (
    Outline,
    OutlineRepairWarning,
    geometry_from_outline,
    geometry_from_outlines,
    scale_to,
    strips_from_polygon,
    wing_from_outline,
    wing_from_outlines,
    with_shape_of,
)

MM = 1e-3
HYP = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def rect(x0, x1, y0, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def ellipse(a, b, xc=0.0, yc=0.0, n=4000):
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([xc + a * np.cos(t), yc + b * np.sin(t)])


def rotation(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def polygon_area_inscribed(a, b, n):
    """Exact area of the n-gon inscribed in an ellipse at equal parameter steps."""
    return 0.5 * n * math.sin(2.0 * math.pi / n) * a * b


def slow_cross_section(xy, y):
    """Independent even-odd scanline: total chord and max x of the polygon's cut at height y."""
    p, q = xy, np.roll(xy, -1, axis=0)
    xs = []
    for (x1, y1), (x2, y2) in zip(p, q):
        if (y1 <= y < y2) or (y2 <= y < y1):
            xs.append(x1 + (y - y1) * (x2 - x1) / (y2 - y1))
    xs.sort()
    if not xs:
        return 0.0, None
    return sum(xs[i + 1] - xs[i] for i in range(0, len(xs), 2)), xs[-1]


# -- analytic shapes ------------------------------------------------------------------------------


def test_rectangle_strips_are_exact():
    R, c, le = 50 * MM, 10 * MM, 2 * MM
    wing = wing_from_outline(rect(le - c, le, 0.0, R), n_strips=200)
    assert wing.n_strips == 200
    np.testing.assert_allclose(wing.c, c, rtol=1e-12)
    np.testing.assert_allclose(wing.e, le, rtol=1e-12)
    np.testing.assert_allclose(wing.d, le - c / 4, rtol=1e-12)
    np.testing.assert_allclose(wing.r, (np.arange(200) + 0.5) * R / 200, rtol=1e-12)
    assert wing.length == pytest.approx(R, rel=1e-12)
    assert wing.area == pytest.approx(R * c, rel=1e-12)
    assert wing.aspect_ratio == pytest.approx(2 * R / c, rel=1e-12)
    # midpoint rule on r^2 is R^2/3 - dr^2/12 exactly; the continuum value is R/sqrt(3)
    errs = []
    for n in (20, 200):
        w = wing_from_outline(rect(le - c, le, 0.0, R), n_strips=n)
        assert w.r2 == pytest.approx(R * math.sqrt(1 / 3 - 1 / (12 * n * n)), rel=1e-12)
        errs.append(abs(w.r2 - R / math.sqrt(3)))
    assert errs[1] < errs[0] / 50


def test_ellipse_area_radii_and_chord_converge():
    a, b, x0 = 10 * MM, 25 * MM, 1 * MM  # chordwise semi-axis a, spanwise b, R = 2b
    n_vert = 4000
    xy = ellipse(a, b, xc=x0, yc=b, n=n_vert)
    S = polygon_area_inscribed(a, b, n_vert)  # the polygon's own exact area (~ pi a b)
    assert S == pytest.approx(math.pi * a * b, rel=1e-5)
    r2_exact = b * math.sqrt(5) / 2  # r2^2 = b^2 + b^2/4 for the ellipse
    r3_exact = b * (7 / 4) ** (1 / 3)
    errors = {}
    for n in (50, 400):
        w = wing_from_outline(xy, n_strips=n)
        assert w.length == pytest.approx(2 * b, rel=1e-12)
        errors[n] = (abs(w.area / S - 1), abs(w.r2 / r2_exact - 1), abs(w.r3 / r3_exact - 1))
        assert errors[n][0] < 2e-3 and errors[n][1] < 1e-3 and errors[n][2] < 1e-3
        u = (w.r - b) / b
        inner = np.abs(u) < 0.9
        chord = 2 * a * np.sqrt(1 - u**2)
        np.testing.assert_allclose(w.c[inner], chord[inner], rtol=2e-5)
        np.testing.assert_allclose(w.e[inner], x0 + chord[inner] / 2, rtol=2e-5)
    for k in range(3):
        assert errors[400][k] < errors[50][k] / 5  # midpoint error ~ n^-1.5 at the tips
    assert w.r2 / w.length == pytest.approx(math.sqrt(5) / 4, rel=1e-4)


def test_semi_ellipse_r2_is_half_the_length():
    a, b = 8 * MM, 40 * MM
    t = np.linspace(0.0, np.pi, 3001)
    xy = np.column_stack([a * np.cos(t), b * np.sin(t)])
    xy = np.vstack([xy, xy[:1]])  # closed explicitly across the base y = 0
    w = wing_from_outline(xy, n_strips=400)
    assert w.length == pytest.approx(b, rel=1e-12)
    assert w.area == pytest.approx(math.pi * a * b / 2, rel=1e-4)
    assert w.r2 == pytest.approx(b / 2, rel=1e-4)  # r2^2 = b^2 / 4
    assert w.r3 == pytest.approx(b * (8 / (15 * math.pi)) ** (1 / 3), rel=1e-4)


def test_notched_outline_chord_is_total_length():
    # two prongs x in [0, 1] and [2, 3] (mm) for y < 8, joined for 8 < y < 10: a U shape
    xy = np.array([[0, 0], [1, 0], [1, 8], [2, 8], [2, 0], [3, 0], [3, 10], [0, 10]]) * MM
    w = wing_from_outline(xy, n_strips=100)
    low, high = w.r < 8 * MM, w.r > 8 * MM
    np.testing.assert_allclose(w.c[low], 2 * MM, rtol=1e-12)
    np.testing.assert_allclose(w.c[high], 3 * MM, rtol=1e-12)
    np.testing.assert_allclose(w.e, 3 * MM, rtol=1e-12)  # most-leading point x = 3
    assert w.area == pytest.approx(2 * 8 * MM**2 + 3 * 2 * MM**2, rel=1e-12)


def test_polygon_with_a_hole():
    # a 10 x 50 mm wing with a 4 mm wide window (a hyaline patch cut out) for 20 < y < 30
    wing = Polygon(rect(-8, 2, 0, 50) * MM, [rect(-5, -1, 20, 30) * MM])
    w = wing_from_outline(wing, n_strips=100)
    window = (w.r > 20 * MM) & (w.r < 30 * MM)
    np.testing.assert_allclose(w.c[window], 6 * MM, rtol=1e-12)
    np.testing.assert_allclose(w.c[~window], 10 * MM, rtol=1e-12)
    np.testing.assert_allclose(w.e, 2 * MM, rtol=1e-12)
    assert w.area == pytest.approx((500 - 40) * MM**2, rel=1e-12)


def test_strips_beyond_the_outline_have_zero_chord():
    # membrane starts 5 mm out from the hinge; the hinge (origin) is within tolerance of it
    xy = rect(-3 * MM, 1 * MM, 1 * MM, 50 * MM)
    w = wing_from_outline(xy, n_strips=50)
    assert np.all(w.c[w.r < 1 * MM] == 0) and np.all(w.e[w.r < 1 * MM] == 0)
    assert np.all(w.c[w.r > 1 * MM] > 0)


@HYP
@given(st.integers(5, 14), st.data())
def test_strips_match_an_independent_scanline(n_vert, data):
    angles = np.sort(
        np.array(
            data.draw(
                st.lists(
                    st.floats(0, 2 * np.pi - 1e-3), min_size=n_vert, max_size=n_vert, unique=True
                )
            )
        )
    )
    gaps = np.diff(np.r_[angles, angles[0] + 2 * np.pi])
    if gaps.min() < 1e-2 or gaps.max() > 2.5:  # keep the star simple around its centre
        return
    radii = np.array(data.draw(st.lists(st.floats(0.3, 1.0), min_size=n_vert, max_size=n_vert)))
    star = np.column_stack([radii * np.cos(angles), 1.05 + radii * np.sin(angles)]) * 0.02
    r, c, e, dr = strips_from_polygon(Polygon(star), 37)
    for ri, ci, ei in zip(r, c, e):
        c_ref, le_ref = slow_cross_section(star, ri)
        assert ci == pytest.approx(c_ref, abs=1e-12)
        if c_ref > 0:
            assert ei == pytest.approx(le_ref, abs=1e-12)


# -- placement ------------------------------------------------------------------------------------


def star_outline(data, scale=0.03):
    """A random star-shaped outline with the hinge on a vertex and the tip the farthest vertex."""
    n = data.draw(st.integers(5, 12))
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False) + np.array(
        data.draw(st.lists(st.floats(-0.2, 0.2), min_size=n, max_size=n))
    )
    radii = np.array(data.draw(st.lists(st.floats(0.4, 1.0), min_size=n, max_size=n)))
    xy = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]) * scale
    xy += np.array(data.draw(st.tuples(st.floats(-1, 1), st.floats(-1, 1))))
    hinge = xy[0]
    tip = xy[int(np.argmax(np.hypot(*(xy - hinge).T)))]
    return xy, hinge, tip


@pytest.mark.filterwarnings("ignore:.*body axis reversed", "ignore:.*behind the hinge")
@HYP
@given(st.data(), st.floats(-math.pi, math.pi))
def test_long_axis_rule_makes_long_axis_perpendicular_to_body(data, body_angle):
    xy, hinge, tip = star_outline(data)
    o = Outline(xy, hinge, tip, implicit_close=True)
    body = np.array([math.cos(body_angle), math.sin(body_angle)])
    perp = np.array([-body[1], body[0]])
    side = float(o.long_axis @ perp)
    if abs(side) < 1e-3:
        return
    turned = o.rotated_to(perp * np.sign(side))
    assert abs(turned.long_axis @ body) < 1e-12
    np.testing.assert_array_equal(turned.hinge, o.hinge)
    assert turned.area == pytest.approx(o.area, rel=1e-12)
    assert turned.length == pytest.approx(o.length, rel=1e-12)
    # the shortest turn: the tip stays on its side of the body axis
    assert turned.long_axis @ perp * side > 0

    # placed in the wing frame: tip on +y at its distance, x = anterior (body axis) coordinate
    g = geometry_from_outline(o, n_strips=20, body_axis=body)
    q = np.asarray(g.fore.exterior.coords)[:-1]
    span = perp * np.sign(side)
    turn = math.atan2(o.long_axis[0] * span[1] - o.long_axis[1] * span[0], o.long_axis @ span)
    moved = (xy - hinge) @ rotation(turn).T  # independent: rotate, then project
    expected = np.column_stack([moved @ body, moved @ span])
    np.testing.assert_allclose(q, expected, atol=1e-12)
    tip_w = ((tip - hinge) @ rotation(turn).T) @ np.array([body, span]).T
    np.testing.assert_allclose(tip_w, [0.0, o.length], atol=1e-12)


@pytest.mark.filterwarnings("ignore:.*body axis reversed", "ignore:.*behind the hinge")
@HYP
@given(st.data(), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi), st.booleans())
def test_placement_is_independent_of_image_rotation_and_mirroring(data, body_angle, turn, mirror):
    xy, hinge, tip = star_outline(data)
    body = np.array([math.cos(body_angle), math.sin(body_angle)])
    if abs((tip - hinge) @ body) > 0.999 * np.hypot(*(tip - hinge)):
        return
    m = np.diag([-1.0, 1.0]) if mirror else np.eye(2)
    t = rotation(turn) @ m
    g0 = geometry_from_outline(
        Outline(xy, hinge, tip, implicit_close=True), n_strips=30, body_axis=body
    )
    g1 = geometry_from_outline(
        Outline(xy @ t.T, t @ hinge, t @ tip, implicit_close=True), n_strips=30, body_axis=t @ body
    )
    np.testing.assert_allclose(
        np.asarray(g1.fore.exterior.coords), np.asarray(g0.fore.exterior.coords), atol=1e-12
    )
    np.testing.assert_allclose(g1.wing.c, g0.wing.c, atol=1e-12)


def forewing_like():
    """A forewing in the wing frame (m): costa along the long axis, the rest behind it."""
    L = 50 * MM
    xy = np.array([[0, 0], [1.5, 0], [1.0, 25], [0, L / MM], [-18, 32], [-20, 20], [-8, 3]]) * MM
    return xy, np.zeros(2), np.array([0.0, L])


@pytest.mark.parametrize("turn", [0.0, 0.7, 2.5, -2.0])
@pytest.mark.parametrize("mirror", [False, True])
def test_leading_edge_is_the_forewings_anterior_margin(turn, mirror):
    xy, h, t = forewing_like()
    m = rotation(turn) @ (np.diag([-1.0, 1.0]) if mirror else np.eye(2))
    o = Outline(xy @ m.T + 0.1, m @ h + 0.1, m @ t + 0.1)
    g = geometry_from_outline(o, n_strips=50)
    np.testing.assert_allclose(np.asarray(g.fore.exterior.coords)[:-1], xy, atol=1e-12)
    assert g.wing.e.max() <= 1.5 * MM + 1e-12  # LE close to the axis, at +x
    flipped = geometry_from_outline(o, n_strips=50, flip=True)
    np.testing.assert_allclose(
        np.asarray(flipped.fore.exterior.coords)[:-1], xy * [-1.0, 1.0], atol=1e-12
    )


def test_reversed_body_axis_is_warned():
    xy, h, t = forewing_like()
    with pytest.warns(UserWarning, match="body axis reversed"):
        geometry_from_outline(Outline(xy, h, t), body_axis=(-1.0, 0.0))
    with pytest.warns(UserWarning, match="weak guess"):  # a symmetric wing
        geometry_from_outline(Outline(rect(-5, 5, 0, 50), (0, 0), (0, 50), unit="mm"))


# -- fore + hind ----------------------------------------------------------------------------------


def test_union_of_rectangles_is_analytic():
    fore = Outline(rect(-8, 2, 0, 50), (0, 0), (0, 50), unit="mm", name="fore")
    hind = Outline(rect(-20, 1, 0, 30), (0, 0), (0, 30), unit="mm", name="hind")
    g = geometry_from_outlines(fore, hind, family="hawkmoth", body_axis=(1.0, 0.0))
    area = (500 + 630 - 9 * 30) * MM**2
    assert g.polygon.area == pytest.approx(area, rel=1e-12)
    assert g.polygon.area == pytest.approx(shapely.union(g.fore, g.hind).area, rel=1e-12)
    w = g.wing
    assert w.area == pytest.approx(area, rel=1e-12)  # breaks on strip edges
    np.testing.assert_allclose(w.c, np.where(w.r < 30 * MM, 22 * MM, 10 * MM), rtol=1e-12)
    np.testing.assert_allclose(w.e, 2 * MM, rtol=1e-12)
    r2 = math.sqrt((22 * 30**3 / 3 + 10 * (50**3 - 30**3) / 3) / 860) * MM
    errs = [
        abs(wing_from_outlines(fore, hind, n_strips=n, body_axis=(1, 0)).r2 - r2) for n in (50, 400)
    ]
    assert errs[0] < 1e-3 * r2 and errs[1] < errs[0] / 30
    assert w.r2 == pytest.approx(r2, rel=1e-5)


@pytest.mark.filterwarnings("ignore:.*behind the hinge")
@HYP
@given(
    st.floats(20, 60),
    st.floats(5, 20),
    st.floats(10, 45),
    st.floats(5, 25),
    st.floats(-0.4, 0.4),
    st.floats(-0.3, 1.2),
    st.floats(-math.pi, math.pi),
    st.sampled_from(["hawkmoth", "silkmoth"]),
)
def test_union_area_is_shapelys_and_at_most_the_sum(
    lf, cf, lh, ch, fore_turn, hind_back, image_turn, family
):
    # image: head toward rot @ +y, wings spread toward rot @ +x; each wing an ellipse with its
    # hinge and tip at the ends of its long axis, turned from the span direction (fore_turn
    # forward-or-back, the hindwing hind_back toward the tail)
    rot = rotation(image_turn)

    def wing(L, c, turn):
        m = rot @ rotation(turn)
        xy = ellipse(L / 2, c / 2, xc=L / 2, n=64) @ m.T
        return Outline(xy, (0.0, 0.0), m @ [L, 0.0], unit="mm", implicit_close=True)

    fore, hind = wing(lf, cf, fore_turn), wing(lh, ch, -hind_back)
    g = geometry_from_outlines(fore, hind, family=family, body_axis=rot @ [0.0, 1.0], n_strips=40)
    assert g.polygon.area == pytest.approx(shapely.union(g.fore, g.hind).area, rel=1e-12)
    assert g.polygon.area <= g.fore.area + g.hind.area + 1e-15
    assert g.polygon.area >= max(g.fore.area, g.hind.area) - 1e-15
    assert g.fore.area == pytest.approx(fore.area, rel=1e-12)  # placement is rigid
    assert g.hind.area == pytest.approx(hind.area, rel=1e-12)
    assert g.hind_angle == pytest.approx(0.0 if family == "hawkmoth" else hind_back, abs=1e-12)


def test_hindwing_rule_by_family_and_override():
    # image: body axis +y (head up), wings spread to +x; hindwing's long axis 50 deg behind the
    # span axis; hinge of each at the origin
    fore = Outline(rect(0, 50, -8, 2), (0, 0), (50, 0), unit="mm")
    psi = math.radians(50)
    L = 30.0
    tip_img = L * np.array([math.cos(psi), -math.sin(psi)])
    hind_xy = ellipse(L / 2, 8, n=200) @ rotation(-psi).T + tip_img / 2
    hind = Outline(hind_xy, (0, 0), tip_img, unit="mm")

    def hind_tip(g):
        # the placed hindwing's farthest vertex from the hinge is its tip
        q = np.asarray(g.hind.exterior.coords)
        return q[np.argmax(np.hypot(*q.T))]

    hawk = geometry_from_outlines(fore, hind, family="hawkmoth", body_axis=(0, 1))
    assert hawk.hind_angle == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(hind_tip(hawk), [0, L * MM], atol=1e-6 * MM)
    with pytest.warns(UserWarning, match="behind the hinge"):
        silk = geometry_from_outlines(fore, hind, family="silkmoth", body_axis=(0, 1))
    assert silk.hind_angle == pytest.approx(psi, rel=1e-12)
    np.testing.assert_allclose(
        hind_tip(silk), [-L * math.sin(psi) * MM, L * math.cos(psi) * MM], atol=1e-6 * MM
    )
    assert silk.area_behind_hinge > 0
    over = geometry_from_outlines(fore, hind, family="silkmoth", hind_angle=0.3)
    assert over.hind_angle == pytest.approx(0.3, rel=1e-12)
    np.testing.assert_allclose(
        hind_tip(over), [-L * math.sin(0.3) * MM, L * math.cos(0.3) * MM], atol=1e-6 * MM
    )
    # a different hindwing angle changes the wing but not the forewing
    assert over.wing != hawk.wing
    np.testing.assert_allclose(
        np.asarray(over.fore.exterior.coords), np.asarray(hawk.fore.exterior.coords)
    )
    with pytest.raises(ValueError, match="body_axis= .* or hind_angle= is needed"):
        geometry_from_outlines(fore, hind, family="silkmoth")
    with pytest.raises(ValueError, match="family"):
        geometry_from_outlines(fore, hind, family="butterfly")
    assert (
        geometry_from_outlines(fore, hind, family="Sphingidae", body_axis=(0, 1)).wing == hawk.wing
    )


def test_anatomical_hinges_keep_the_digitised_offsets():
    # forewing hinge at the origin, hindwing hinge 6 mm caudal (body axis +y in the image)
    fore = Outline(rect(0, 50, -8, 1), (0, 0), (50, 0), unit="mm")
    hind = Outline(rect(0, 30, -20, -5), (0, -6), (30, -6), unit="mm")
    g = geometry_from_outlines(fore, hind, body_axis=(0, 1), hinges="anatomical")
    # origin one third of the way from the fore to the hind hinge: (0, -2); x = anterior
    np.testing.assert_allclose(
        sorted(set(np.round(np.asarray(g.fore.exterior.coords)[:, 0] / MM, 9))), [-6, 3]
    )
    np.testing.assert_allclose(
        sorted(set(np.round(np.asarray(g.hind.exterior.coords)[:, 0] / MM, 9))), [-18, -3]
    )


def test_fore_and_hind_that_do_not_touch():
    fore = Outline(rect(0, 50, -8, 1), (0, 0), (50, 0), unit="mm", source="fore.csv")
    hind = Outline(rect(0, 30, -40, -25), (0, -26), (30, -26), unit="mm", source="hind.csv")
    with pytest.raises(ValueError, match=r"fore.csv, hind.csv: .*do not touch .*gap 17 mm"):
        geometry_from_outlines(fore, hind, body_axis=(0, 1), hinges="anatomical")
    # touching at one point only: no single wing
    fore = Outline(rect(-10, 0, 0, 50), (0, 0), (0, 50), unit="mm")
    hind = Outline(rect(0, 10, -30, 0), (0, 0), (0, -30), unit="mm")
    with pytest.raises(ValueError, match="only touch"):
        geometry_from_outlines(fore, hind, family="silkmoth", body_axis=(1, 0))


# -- bad input ------------------------------------------------------------------------------------


def write_csv(path, xy, header="x,y\n"):
    path.write_text(header + "".join(f"{x},{y}\n" for x, y in xy))
    return path


def test_csv_units_and_declarations(tmp_path):
    xy = rect(-8, 2, 0, 50)
    plain = write_csv(tmp_path / "fore.csv", xy)
    o = Outline.from_csv(plain, unit="mm", hinge=(0, 0), tip=(0, 50))
    np.testing.assert_allclose(o.xy, xy * MM)
    np.testing.assert_allclose(o.tip, [0, 50 * MM])
    assert o.name == "fore" and o.source == str(plain)
    declared = write_csv(
        tmp_path / "d.csv", xy / 10, "# unit: cm\n# hinge: 0, 0\n# tip: 0, 5\n# name: FW\nx,y\n"
    )
    o2 = Outline.from_csv(declared)
    np.testing.assert_allclose(o2.xy, xy * MM, rtol=1e-12)
    assert o2.name == "FW"
    column = tmp_path / "col.csv"
    column.write_text("x,y,unit\n" + "".join(f"{x * 1e3},{y * 1e3},um\n" for x, y in xy))
    o3 = Outline.from_csv(column, hinge=(0, 0), tip=(0, 50e3))
    np.testing.assert_allclose(o3.xy, xy * MM, rtol=1e-12)
    with pytest.raises(ValueError, match=r"d\.csv: the file declares unit 'cm' but unit='mm'"):
        Outline.from_csv(declared, unit="mm")


def test_json_outline(tmp_path):
    p = tmp_path / "hind.json"
    p.write_text(
        json.dumps(
            {"unit": "mm", "hinge": [0, 0], "tip": [0, 30], "xy": rect(-20, 1, 0, 30).tolist()}
        )
    )
    o = Outline.from_json(p)
    assert o.area == pytest.approx(21 * 30 * MM**2)
    p.write_text(json.dumps({"hinge": [0, 0], "tip": [0, 30], "xy": rect(-20, 1, 0, 30).tolist()}))
    with pytest.raises(ValueError, match=r"hind\.json: the length unit is missing"):
        Outline.from_json(p)


@pytest.mark.parametrize(
    "xy, hinge, tip, match",
    [
        (
            [[0, 0], [10, 10], [10, 0], [0, 10]],
            (0, 0),
            (10, 5),
            "not a simple polygon.*Self-inters",
        ),
        ([[0, 0], [10, 0]], (0, 0), (10, 0), "at least 3"),
        ([[0, 0], [10, 0], [0, 0]], (0, 0), (10, 0), "at least 3"),
        ([[0, 0], [5, 0], [10, 0]], (0, 0), (10, 0), "zero area"),
        (rect(0, 5, 0, 50), (30, 30), (2, 50), "hinge .* outside the outline"),
        (rect(0, 5, 0, 50), (0, 0), (40, 90), "tip .* outside the outline"),
        (rect(0, 5, 0, 50), (0, 0), (0, 0), "coincides with the hinge"),
        ([[0, 0], [1, np.nan], [0, 1]], (0, 0), (0, 1), "finite"),
    ],
)
def test_bad_outlines_are_rejected_naming_the_file(tmp_path, xy, hinge, tip, match):
    path = write_csv(tmp_path / "bad_wing.csv", xy)
    with pytest.raises(ValueError, match=match) as err:
        Outline.from_csv(path, unit="mm", hinge=hinge, tip=tip)
    assert "bad_wing.csv" in str(err.value)


def test_open_outline(tmp_path):
    t = np.linspace(0.0, np.pi, 60)
    arc = np.column_stack([10 * np.cos(t), 40 * np.sin(t)])  # the base edge is missing
    path = write_csv(tmp_path / "open.csv", arc)
    with pytest.raises(ValueError, match=r"open\.csv: outline looks open"):
        Outline.from_csv(path, unit="mm", hinge=(0, 0), tip=(0, 40))
    closed = write_csv(tmp_path / "closed.csv", np.vstack([arc, arc[:1]]))
    assert Outline.from_csv(closed, unit="mm", hinge=(0, 0), tip=(0, 40)).area > 0
    assert (
        Outline.from_csv(path, unit="mm", hinge=(0, 0), tip=(0, 40), implicit_close=True).area > 0
    )


def test_units_missing_or_unknown(tmp_path):
    path = write_csv(tmp_path / "nounit.csv", rect(0, 5, 0, 50))
    with pytest.raises(ValueError, match=r"nounit\.csv: the length unit is missing"):
        Outline.from_csv(path, hinge=(0, 0), tip=(0, 50))
    with pytest.raises(ValueError, match=r"nounit\.csv: unknown length unit 'inch'"):
        Outline.from_csv(path, unit="inch", hinge=(0, 0), tip=(0, 50))
    with pytest.raises(ValueError, match=r"nounit\.csv: the hinge landmark is missing"):
        Outline.from_csv(path, unit="mm")
    rows = tmp_path / "rows.csv"
    rows.write_text("x,y\n0,0\n5,zero\n")
    with pytest.raises(ValueError, match=r"rows\.csv: line 3: expected x, y"):
        Outline.from_csv(rows, unit="mm", hinge=(0, 0), tip=(0, 50))
    with pytest.raises(ValueError, match=r"missing\.csv: cannot read"):
        Outline.from_csv(tmp_path / "missing.csv", unit="mm", hinge=(0, 0), tip=(0, 5))


def test_repair_only_with_a_warning():
    # a rectangle whose tip corner was digitised with a small loop
    twisted = [[0, 0], [10, 0], [10, 50], [0, 48], [1, 50]]
    with pytest.raises(ValueError, match="repair=True"):
        Outline(twisted, (0, 0), (10, 50), unit="mm")
    with pytest.warns(OutlineRepairWarning, match="make_valid"):
        o = Outline(twisted, (0, 0), (10, 50), unit="mm", repair=True)
    assert o.polygon.is_valid
    x = 48 / 49.8  # edges (10,50)-(0,48) and (1,50)-(0,0) cross at (x, 50 x)
    main = Polygon([[0, 0], [10, 0], [10, 50], [x, 50 * x]]).area  # the loop cut off
    assert o.area / MM**2 == pytest.approx(main, rel=1e-9)
    with pytest.raises(ValueError, match="not a simple polygon"):
        wing_from_outline(np.array(twisted, dtype=float) * MM)


def test_wing_frame_outline_checks():
    with pytest.raises(ValueError, match=r"hinge \(0, 0\) lies .* outside"):
        wing_from_outline(rect(10, 20, 30, 60) * MM)
    with pytest.raises(ValueError, match="behind the hinge"):
        wing_from_outline(rect(-1, 1, -50, -0.01) * MM)
    with pytest.raises(ValueError, match="n_strips"):
        wing_from_outline(rect(-1, 1, 0, 50) * MM, n_strips=0)
    with pytest.raises(ValueError, match="Outline"):
        geometry_from_outlines(rect(-1, 1, 0, 50), None)


# -- morphometrics, size and shape ----------------------------------------------------------------


def test_morphometrics_table_by_hand():
    R, c, n = 0.05, 0.02, 200
    moth = Moth(
        wing_from_outline(rect(-0.015, 0.005, 0, R), n_strips=n),
        Body(mass=1.6e-3, wing_mass=5e-5, length=0.045, hinge=(0.003, -0.001)),
        name="rect",
    )
    row = morphometrics(moth)
    assert set(row) == set(MORPHOMETRIC_UNITS)
    r2 = R * math.sqrt(1 / 3 - 1 / (12 * n * n))
    r3 = R * (1 / 4 - 1 / (8 * n * n)) ** (1 / 3)  # midpoint sum of r^3 is R^4/4 - R^4/(8 n^2)
    expect = {
        "S": 1e-3,
        "R": R,
        "c_bar": c,
        "AR": 5.0,
        "r2": r2,
        "r3": r3,
        "r2_hat": r2 / R,
        "r3_hat": r3 / R,
        "wing_loading": 1.6e-3 / 2e-3,
        "mass": 1.6e-3,
        "wing_mass": 5e-5,
        "body_mass": 1.5e-3,
        "body_length": 0.045,
        "body_width": math.sqrt(6 * 1.5e-3 / (math.pi * 0.045 * 1000.0)),
    }
    for key, value in expect.items():
        assert row[key] == pytest.approx(value, rel=1e-12), key
    assert row["body_width"] == pytest.approx(7.97885e-3, rel=1e-5)
    assert row["name"] == "rect" and MORPHOMETRIC_UNITS["S"] == "m^2"


def test_scale_to_and_with_shape_of():
    ell = wing_from_outline(ellipse(8 * MM, 20 * MM, yc=20 * MM, n=400), n_strips=100)
    box = Wing.rectangle(0.06, 0.012, n_strips=80, name="box")
    s = scale_to(ell, length=0.03, area=2e-4)
    assert s.length == pytest.approx(0.03, rel=1e-12) and s.area == pytest.approx(2e-4, rel=1e-12)
    assert s.r2 / s.length == pytest.approx(ell.r2 / ell.length, rel=1e-12)
    mixed = with_shape_of(ell, box)
    assert mixed.length == pytest.approx(ell.length, rel=1e-12)
    assert mixed.area == pytest.approx(ell.area, rel=1e-12)
    assert mixed.r2 / mixed.length == pytest.approx(math.sqrt(1 / 3 - 1 / (12 * 80**2)), rel=1e-12)
    np.testing.assert_allclose(mixed.c / mixed.mean_chord, 1.0, rtol=1e-12)
    np.testing.assert_allclose(mixed.e / mixed.c, 0.25, rtol=1e-12)
    assert mixed.n_strips == 80 and "box shape" in mixed.name


def test_wing_survives_pickling_through_a_foreign_buffer():
    """A wing unpickled from a protocol-5 out-of-band buffer (as Dask sends it) owns contiguous
    float64 arrays the kernel accepts, with the same r2 as the original."""
    import pickle

    import mothbem as mb

    wing = mb.example_moth().wing
    buffers = []
    data = pickle.dumps(wing, protocol=5, buffer_callback=buffers.append)
    back = pickle.loads(data, buffers=[memoryview(bytes(b.raw())) for b in buffers])
    assert back.r.flags.c_contiguous and back.r.dtype == np.float64
    assert back.r2 == wing.r2
    np.testing.assert_array_equal(back.c, wing.c)


def test_hinge_on_a_stalk_points_at_landmark_tol():
    """A petiolate hindwing: the blade (a 10 x 40 mm rectangle) starts 8 mm out from the hinge
    on a stalk that was not digitised, 8/48 = 0.17 of the hinge-tip distance."""
    blade = rect(-5, 5, 8, 48)
    with pytest.raises(ValueError, match=r"landmark_tol=0\.1") as err:
        Outline(blade, (0, 0), (0, 48), unit="mm")
    msg = str(err.value)
    assert "petiolate" in msg and "unit" not in msg.split("outside the outline")[1]
    assert Outline(blade, (0, 0), (0, 48), unit="mm", landmark_tol=0.2).area > 0
