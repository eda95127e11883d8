"""Landmark tracks: an optional landmark with a long gap is dropped (named, with its frames),
not fatal; a required one's still fails the file; unit mix-ups show in the lengths."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import mothbem as mb
from mothbem.exceptions import InputError, PlausibilityWarning, TrackWarning
from mothbem.io.landmarks import read_landmarks
from mothbem.kinematics import extract_kinematics
from mothbem.tracks.synthetic import synthesize_tracks
from mothbem.tracks.tracks import OPTIONAL_ROLES, tracks_from_arrays


def _recording(**kw):
    kin = mb.kinematics.extraction_consistent(mb.example_kinematics())
    return synthesize_tracks(kin, n_wingstrokes=4, noise=1e-4, seed=4, **kw)


def _blank(rec, role: str, rows: slice) -> None:
    rec.landmarks[rec.columns[role]][rows] = np.nan


@pytest.mark.parametrize("role", OPTIONAL_ROLES)
def test_optional_landmark_with_a_long_gap_is_dropped(role: str) -> None:
    rec = _recording()
    _blank(rec, role, slice(40, 46))  # rows 40-45: 6 frames, max_gap 3
    with pytest.warns(TrackWarning) as got:
        tr = rec.tracks(max_gap=3)
    msg = str(got[0].message)
    name = rec.columns[role]
    assert f"optional landmark {name!r} (role {role!r}) dropped" in msg
    assert "undigitised for 6 consecutive frames, frames 40-45 (more than max_gap=3)" in msg
    assert role not in tr.positions and role not in tr.names and role in tr.dropped
    assert tr.n_frames == rec.n_frames  # nothing else lost
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        ks = extract_kinematics(tr)
    assert ks.provenance.settings["dropped_landmarks"] == {role: tr.dropped[role]}


def test_dropped_landmark_through_the_file(tmp_path) -> None:
    rec = _recording()
    _blank(rec, "hinge_left", slice(10, 20))  # file rows 10-19 are frames 11-20 (1-based)
    path = rec.to_csv(tmp_path / "gappy.csv")
    with pytest.warns(TrackWarning, match=r"gappy\.csv.*'hinge_L'.*frames 11-20"):
        tr = read_landmarks(path, rec.columns, fps=rec.fps, wind=rec.wind)
    assert "hinge_left" not in tr.positions and tr.sha256 == mb.provenance.file_sha256(path)


def test_optional_landmark_digitised_late_does_not_trim_the_file() -> None:
    rec = _recording()
    _blank(rec, "abdomen", slice(0, 30))
    with pytest.warns(TrackWarning, match=r"frames 0-29"):
        tr = rec.tracks()
    assert tr.frames[0] == 0 and tr.n_frames == rec.n_frames


def test_short_gaps_in_optional_landmarks_are_filled() -> None:
    rec = _recording()
    _blank(rec, "abdomen", slice(40, 43))
    with warnings.catch_warnings():
        warnings.simplefilter("error", TrackWarning)
        tr = rec.tracks(max_gap=3)
    assert not tr.digitised["abdomen"][40:43].any() and not tr.dropped


def test_required_landmark_gap_still_fails() -> None:
    rec = _recording()
    _blank(rec, "wingtip", slice(40, 46))
    with pytest.raises(InputError, match=r"'wingtip_R' \(role 'wingtip'\).*frames 40-45"):
        rec.tracks(max_gap=3)


def test_lengths_in_the_wrong_unit_warn() -> None:
    rec = _recording()
    body = np.linalg.norm(np.subtract(rec.geometry.head, rec.geometry.abdomen))  # 35.1 mm
    with pytest.warns(PlausibilityWarning) as got:
        tracks_from_arrays(rec.landmarks, rec.columns, fps=rec.fps, unit="m", wind=rec.wind)
    msgs = [str(w.message) for w in got]
    b = next(m for m in msgs if "body length" in m)
    assert "head to abdomen" in b and "(0.001 to 0.2 m)" in b
    assert float(b.split("body length ")[1].split(" m")[0]) == pytest.approx(1e3 * body, rel=1e-3)
    w = next(m for m in msgs if "wing length" in m)
    got = float(w.split("wing length ")[1].split(" m")[0])
    assert got == pytest.approx(1e3 * rec.geometry.wing_length, rel=1e-3)


def test_kinematics_like_protocol() -> None:
    """Kinematics (read-only n, beta_r) and a plain wrapper both drive the generator."""
    kin = mb.example_kinematics()
    wrapped = mb.kinematics.PerturbedKinematics(kin, {})
    a = synthesize_tracks(kin, n_wingstrokes=1, seed=0)
    b = synthesize_tracks(wrapped, n_wingstrokes=1, seed=0)
    for nm, arr in a.landmarks.items():
        np.testing.assert_array_equal(arr, b.landmarks[nm])
