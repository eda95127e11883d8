"""read_kinematics_meta: the [meta] table of a kinematics file, as written."""

from __future__ import annotations

import pytest

import mothbem as mb
from mothbem.exceptions import FileFormatError
from mothbem.io.kinematics_file import read_kinematics_meta, write_kinematics


def test_meta_round_trip(tmp_path) -> None:
    meta = {"sources": ["a.csv", "b.csv"], "wingstrokes_kept": 7, "trimmed": False, "x": 0.5}
    path = write_kinematics(mb.example_kinematics(), tmp_path / "k.toml", meta=meta)
    assert read_kinematics_meta(path) == meta
    bare = write_kinematics(mb.example_kinematics(), tmp_path / "bare.toml")
    assert read_kinematics_meta(bare) == {}


def test_meta_errors(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("meta = 3\n")
    with pytest.raises(FileFormatError, match="meta must be a table"):
        read_kinematics_meta(bad)
    bad.write_text("meta = [\n")
    with pytest.raises(FileFormatError, match="not a valid TOML"):
        read_kinematics_meta(bad)
    with pytest.raises(FileFormatError, match="no such file"):
        read_kinematics_meta(tmp_path / "missing.toml")
    moth = tmp_path / "moth.toml"
    moth.write_text('format = "mothbem-moth"\n')
    with pytest.raises(FileFormatError, match="moth file"):
        read_kinematics_meta(moth)
