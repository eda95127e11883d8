"""The checkpoint: an interrupted or failed sweep, run again, recomputes nothing it has (chunk
calls counted) and loses nothing; another sweep's folder is refused, naming what differs."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pandas as pd
import pytest

import mothbem as mb
from mothbem.kinematics import FitQuality, KinematicsSet, Wingstroke
from mothbem.sweeps import SweepInterrupted, checkpoint, chunks, run

VARY = {"n": [24.0, 25.0, 26.0, 27.0], "alpha_mean": [1.4, 1.5]}
KW = dict(chunk_size=2, n_samples=64, progress=False)


class Counting:
    """run_chunk, counted, raising ``error`` at call number ``fail_at``."""

    def __init__(self, fail_at=None, error=KeyboardInterrupt):
        self.calls = 0
        self.fail_at, self.error = fail_at, error
        self.real = chunks.run_chunk

    def __call__(self, *args):
        self.calls += 1
        if self.calls == self.fail_at:
            raise self.error("stop")
        return self.real(*args)


@pytest.fixture
def reference(base):
    return mb.sweep(*base, VARY, **KW)


@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError])
def test_rerun_recomputes_nothing_it_has(base, tmp_path, monkeypatch, reference, error):
    ck = tmp_path / "ck"
    first = Counting(fail_at=3, error=error)
    monkeypatch.setattr(chunks, "run_chunk", first)
    with pytest.raises(error) as info:
        mb.sweep(*base, VARY, checkpoint=ck, **KW)
    if error is KeyboardInterrupt:
        assert isinstance(info.value, SweepInterrupted)
        assert len(info.value.frame) == 4 and info.value.checkpoint == ck
        pd.testing.assert_frame_equal(info.value.frame, reference.iloc[:4])
        prov = info.value.frame.attrs["provenance"]
        assert prov["status"] == "interrupted" and (info.value.done, info.value.total) == (2, 4)
        assert prov["settings"]["cases_by_status"] == {"ok": 4, "failed": 0, "not trimmed": 0}
    assert sorted(p.name for p in ck.glob("chunk-*.parquet")) == [
        "chunk-000000.parquet",
        "chunk-000001.parquet",
    ]
    again = Counting()
    monkeypatch.setattr(chunks, "run_chunk", again)
    df = mb.sweep(*base, VARY, checkpoint=ck, **KW)
    assert again.calls == 2  # chunks 2 and 3 only
    pd.testing.assert_frame_equal(df, reference)
    third = Counting()
    monkeypatch.setattr(chunks, "run_chunk", third)
    pd.testing.assert_frame_equal(mb.sweep(*base, VARY, checkpoint=ck, **KW), reference)
    assert third.calls == 0
    assert json.loads((ck / "manifest.json").read_text())["n_chunks"] == 4


def test_another_sweeps_folder_is_refused(base, tmp_path):
    ck = tmp_path / "ck"
    mb.sweep(*base, VARY, checkpoint=ck, **KW)
    with pytest.raises(mb.InputError, match="different sweep.*vary"):
        mb.sweep(*base, {"n": [24.0]}, checkpoint=ck, **KW)
    with pytest.raises(mb.InputError, match="different sweep.*moth"):
        moth = base[0].replace(name="other")
        mb.sweep(moth, base[1], VARY, checkpoint=ck, **KW)
    samples = r"option 'n_samples' \(n_samples here 128, in the checkpoint 64\)"
    with pytest.raises(mb.InputError, match=f"different sweep.*{samples}"):
        mb.sweep(*base, VARY, checkpoint=ck, **{**KW, "n_samples": 128})
    with pytest.raises(mb.InputError, match="different sweep.*task"):
        mb.sweep(*base, VARY, checkpoint=ck, task="trim", **KW)
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(mb.InputError, match="not a sweep checkpoint"):
        mb.sweep(*base, VARY, checkpoint=other, **KW)


def _stroke(kin, i, n, alpha_pp):
    angles = ("chi", "beta", "phi", "alpha", "theta")
    k = kin.replace(n=n)
    for v in angles:
        k = k.with_mean_pp(v, kin.mean(v) + 0.02 * (2 * i - 1))
    pp = {v: kin.pp(v) * (0.9 + 0.2 * i) for v in angles} | {"alpha": alpha_pp}
    zero = dict.fromkeys(angles, 0.0)
    quality = FitQuality(zero, zero, zero, zero, pp, 100, 0.0, 0.0, 0.0)
    return Wingstroke(k, 0.0, n, 0.0, 0.0, quality, True, (), i, "r", (0, 99))


@pytest.mark.filterwarnings("ignore::mothbem.exceptions.MothbemWarning")
def test_bounds_sets_that_look_alike_are_told_apart(base, tmp_path):
    moth, kin = base
    a = kin.pp("alpha")
    ks1 = KinematicsSet([_stroke(kin, 0, 25.0, 0.9 * a), _stroke(kin, 1, 27.0, 1.1 * a)], name="s")
    ks2 = KinematicsSet([_stroke(kin, 0, 25.0, 0.9 * a), _stroke(kin, 1, 27.0, 1.2 * a)], name="s")
    assert repr(ks1) == repr(ks2) and ks1.bounds != ks2.bounds  # the same summary
    ck = tmp_path / "ck"
    kw = dict(task="trim", n_zeros=1, max_starts=1, n_samples=64, progress=False, checkpoint=ck)
    mb.sweep(moth, kin, {"n": [26.0]}, bounds=ks1, **kw)
    manifest = json.loads((ck / "manifest.json").read_text())
    shown = manifest["options"]["bounds"]
    assert shown["bounds"]["n"] == [25.0, 27.0] and shown["wingstrokes"] == 2
    assert shown["bounds"]["alpha_pp"] == [0.9 * a, 1.1 * a]
    moved = rf"bounds\.bounds\.alpha_pp here \[{0.9 * a!r}, {1.2 * a!r}\], in the checkpoint"
    with pytest.raises(mb.InputError, match=rf"different sweep: its option 'bounds' \({moved}"):
        mb.sweep(moth, kin, {"n": [26.0]}, bounds=ks2, **kw)
    same = KinematicsSet([_stroke(kin, 0, 25.0, 0.9 * a), _stroke(kin, 1, 27.0, 1.1 * a)], name="s")
    mb.sweep(moth, kin, {"n": [26.0]}, bounds=same, **kw)  # the same content is accepted


class _Bar:
    """A progress bar whose first update after a chunk raises KeyboardInterrupt (Ctrl-C in
    the main thread, while the worker threads are on their chunks)."""

    def __init__(self, release, started=None, running=0):
        self.calls, self.release = 0, release
        self.started, self.running = started, running

    def update(self, n):
        self.calls += 1
        if self.calls == 2:  # the first is the count loaded from the checkpoint
            # Ctrl-C once the threads are on their next chunks (the thread that finished the
            # first picks its next one on its own: on a busy host that can come after this)
            deadline = time.monotonic() + 60.0
            while self.started is not None and len(self.started) < self.running:
                assert time.monotonic() < deadline, "the threads never started their chunks"
                time.sleep(0.005)
            self.release.set()
            raise KeyboardInterrupt

    def close(self):
        pass


def test_ctrl_c_keeps_the_trims_the_threads_are_on(base, tmp_path, monkeypatch):
    vary = {"n": [24.0, 25.0, 26.0, 27.0]}
    kw = dict(task="trim", n_zeros=1, max_starts=3, n_samples=64, chunk_size=1, progress=False)
    reference = mb.sweep(*base, vary, n_workers=1, **kw)
    release, started = threading.Event(), []
    real, real_progress = chunks.run_chunk, run._progress

    def chunk(task, shared, cols, *halted):
        i = vary["n"].index(float(cols["n"][0]))
        started.append(i)
        if i != 0:  # the others run until Ctrl-C has come
            assert release.wait(60)
        return real(task, shared, cols, *halted)

    monkeypatch.setattr(chunks, "run_chunk", chunk)
    monkeypatch.setattr(run, "_progress", lambda total, enabled: _Bar(release, started, 3))
    ck = tmp_path / "ck"
    with pytest.raises(SweepInterrupted) as info:
        mb.sweep(*base, vary, n_workers=2, checkpoint=ck, **kw)
    kept = sorted(started)
    assert 0 in kept and 1 in kept and 2 in kept  # chunk 0 done; 1 and 2 were running
    assert sorted(int(p.stem[-6:]) for p in ck.glob("chunk-*.parquet")) == kept
    rows = [vary["n"].index(n) for n in info.value.frame.n]
    assert rows == kept and info.value.done == len(kept)
    pd.testing.assert_frame_equal(
        info.value.frame, reference.iloc[kept].reset_index(drop=True), check_dtype=False
    )
    again = []
    monkeypatch.setattr(chunks, "run_chunk", lambda *a: again.append(1) or real(*a))
    monkeypatch.setattr(run, "_progress", real_progress)
    df = mb.sweep(*base, vary, n_workers=2, checkpoint=ck, **kw)
    assert len(again) == 4 - len(kept)  # only the chunks that never started
    pd.testing.assert_frame_equal(df, reference)


def test_the_same_sweep_under_other_labels_or_cores_is_recognised(base, tmp_path, monkeypatch):
    """Equal coefficient sets under two names, and a trim sweep resumed on another number of
    cores without chunk_size (whose default depends on them): the same sweep, nothing
    recomputed, the same rows."""
    ck = tmp_path / "ck"
    vary = {"n": [24.0, 25.0, 26.0, 27.0], "phi_pp": [1.9, 2.0]}
    kw = dict(task="trim", n_zeros=1, n_samples=64, progress=False, checkpoint=ck)
    first = mb.sweep(*base, vary, aerodynamics=mb.Aerodynamics(), n_workers=1, **kw)
    assert mb.Aerodynamics() == mb.Aerodynamics.manduca()  # equal, but named differently
    counting = Counting()
    monkeypatch.setattr(chunks, "run_chunk", counting)
    again = mb.sweep(*base, vary, aerodynamics=mb.Aerodynamics.manduca(), n_workers=2, **kw)
    assert counting.calls == 0
    pd.testing.assert_frame_equal(again, first)
    # a numpy bool is the bool it holds; a different value is another sweep
    assert checkpoint.digest(np.True_) == checkpoint.digest(True) != checkpoint.digest(False)


def test_a_folder_of_an_older_format_is_refused(base, tmp_path):
    ck = tmp_path / "ck"
    mb.sweep(*base, VARY, checkpoint=ck, **KW)
    manifest = ck / "manifest.json"
    data = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**data, "mothbem_sweep": 1}))
    with pytest.raises(mb.InputError, match="another mothbem .manifest format 1, this one"):
        mb.sweep(*base, VARY, checkpoint=ck, **KW)


def test_a_halted_trim_chunk_stops_its_trim_and_keeps_nothing(base):
    """The second Ctrl-C's signal: a chunk whose event is set stops at the trim's first kernel
    call, as Ctrl-C would (an unset event: the chunk's rows, trimmed)."""
    cols = {"n": np.array([25.0, 26.0])}
    opts = {"n_samples": 64, "n_zeros": 1, "n_workers": 1}
    halted = threading.Event()
    rows = chunks.trim_chunk(*base, cols, opts, halted)
    assert list(rows["status"]) == ["ok", "ok"]
    halted.set()
    with pytest.raises(KeyboardInterrupt):
        chunks.trim_chunk(*base, cols, opts, halted)
