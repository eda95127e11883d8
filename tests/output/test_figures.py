"""The wing figure (issue 3): writes PNG and SVG, draws what it says."""

from __future__ import annotations

import numpy as np
import pytest

from mothbem.geometry.morphology import Wing
from mothbem.geometry.outline import Outline, geometry_from_outlines
from mothbem.output.figures import plot_wing


def geometry():
    fore = Outline([[-8, 0], [2, 0], [2, 50], [-8, 50]], (0, 0), (0, 50), unit="mm")
    hind = Outline([[-20, 0], [1, 0], [1, 30], [-20, 30]], (0, 0), (0, 30), unit="mm")
    return geometry_from_outlines(fore, hind, body_axis=(1, 0), n_strips=40)


def test_png_and_svg(tmp_path):
    g = geometry()
    ax = plot_wing(g, path=tmp_path / "wing.png")
    assert (tmp_path / "wing.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    labels = [line.get_label() for line in ax.get_lines()]
    for label in ("outline", "pitching axis (x = 0)", "quarter chord", "forewing", "hindwing"):
        assert label in labels
    quarter = next(line for line in ax.get_lines() if line.get_label() == "quarter chord")
    x, y = quarter.get_data()
    np.testing.assert_allclose(x, g.wing.r * 1e3)
    np.testing.assert_allclose(y, (g.wing.e - g.wing.c / 4) * 1e3)  # 2 - c/4, in mm
    plot_wing(g.wing, path=tmp_path / "wing.svg")
    assert "<svg" in (tmp_path / "wing.svg").read_text()[:500]


def test_draws_into_given_axes_and_rejects_bad_input(tmp_path):
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert plot_wing(Wing.rectangle(0.05, 0.01), ax=ax) is ax
    with pytest.raises(ValueError, match="unknown figure format '.jpeg'"):
        plot_wing(geometry(), path=tmp_path / "wing.jpeg")
    assert not (tmp_path / "wing.jpeg").exists()
    with pytest.raises(ValueError, match="Wing or a WingGeometry"):
        plot_wing([1, 2, 3])
