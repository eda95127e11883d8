"""The demo's outputs name files where they end up: no staging folder (gone once the command
has finished) appears in any table, report or saved file."""

from __future__ import annotations

from mothbem.cli.app import main


def test_no_staging_path_in_any_output(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out-dir", str(out), "--quick"]) in (0, 1)
    capsys.readouterr()
    stage_marker = f"/.{out.name}."  # staged_dir's temporary sibling: PARENT/.NAME.XXXX
    texts = {
        p.name: p.read_text(encoding="utf-8", errors="replace")
        for p in out.iterdir()
        if p.suffix in (".csv", ".toml", ".html", ".svg")
    }
    assert any(name.endswith("_wingstrokes.csv") for name in texts)
    for name, text in texts.items():
        assert stage_marker not in text, name
    assert str(out / "individual_1_landmarks.csv") in texts["individual_1_wingstrokes.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo"]
