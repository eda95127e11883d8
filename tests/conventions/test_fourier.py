"""Setting a series' mean and peak-to-peak (docs/model.md section 2), against hand calculations."""

from __future__ import annotations

import numpy as np
import pytest

from mothbem.conventions.fourier import peak_to_peak, set_mean_pp
from mothbem.exceptions import InputError


def test_set_mean_pp_by_hand() -> None:
    # x(t) = 1 + 2 cos(2 pi t): mean 1, max 3, min -1, so pp0 = 4. Setting mean 0.5 and pp 2
    # scales the harmonic by 2/4: x'(t) = 0.5 + 1 cos(2 pi t).
    a = [1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert peak_to_peak(a) == pytest.approx(4.0, abs=1e-12)
    np.testing.assert_allclose(set_mean_pp(a, 0.5, 2.0), [0.5, 1.0, 0, 0, 0, 0, 0], atol=1e-12)
    # With pp0 given (here 3, whatever the series' own p-p), the scale is pp / pp0 = 0.5
    # exactly: x'(t) = 3 + 0.25 cos(4 pi t) + 0.5 sin(2 pi t).
    b = np.array([-2.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0])
    got = set_mean_pp(b, 3.0, 1.5, pp0=3.0)
    np.testing.assert_array_equal(got, [3.0, 0.0, 0.25, 0.0, 0.5, 0.0, 0.0])


def test_set_mean_pp_vectorised_over_rows_and_batches() -> None:
    rng = np.random.default_rng(1)
    c = rng.normal(size=(2, 3, 7))
    mean = rng.normal(size=(2, 3))
    pp = rng.uniform(0.5, 2.0, size=(2, 3))
    pp0 = np.array([[peak_to_peak(r) for r in batch] for batch in c])
    got = set_mean_pp(c, mean, pp)
    given = set_mean_pp(c, mean, pp, pp0=pp0)
    np.testing.assert_array_equal(got, given)
    for i in range(2):
        for j in range(3):
            row = set_mean_pp(c[i, j], mean[i, j], pp[i, j])
            np.testing.assert_array_equal(got[i, j], row)
            # by hand: a0 = mean, harmonics times pp / pp0
            np.testing.assert_allclose(row[0], mean[i, j], rtol=0, atol=0)
            np.testing.assert_allclose(row[1:], c[i, j, 1:] * pp[i, j] / pp0[i, j], rtol=1e-15)
            assert peak_to_peak(row) == pytest.approx(pp[i, j], rel=1e-10)
    # one pp0 per row, broadcast over a batch of the same series (the trim search's use)
    same = np.broadcast_to(c[0], (4, 3, 7))
    m4, p4 = rng.normal(size=(4, 3)), rng.uniform(0.5, 2.0, size=(4, 3))
    np.testing.assert_array_equal(set_mean_pp(same, m4, p4, pp0=pp0[0]), set_mean_pp(same, m4, p4))


def test_set_mean_pp_constant_series() -> None:
    flat = [0.3, 0, 0, 0, 0, 0, 0]
    np.testing.assert_array_equal(set_mean_pp(flat, 0.7, 0.0), [0.7, 0, 0, 0, 0, 0, 0])
    with pytest.raises(InputError, match="pp.*constant series"):
        set_mean_pp(flat, 0.7, 1.0)
    rows = np.array([flat, [0.0, 1.0, 0, 0, 0, 0, 0]])
    with pytest.raises(InputError, match="constant series"):
        set_mean_pp(rows, [0.0, 0.0], [1.0, 1.0])
    np.testing.assert_allclose(
        set_mean_pp(rows, [0.0, 0.0], [0.0, 1.0]), [[0, 0, 0, 0, 0, 0, 0], [0, 0.5, 0, 0, 0, 0, 0]]
    )
