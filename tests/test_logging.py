"""Module loggers: what bondlab reports through ``logging`` (and that it stays quiet)."""

from __future__ import annotations

import logging

from bondlab.batch import run_batch
from bondlab.io.sequence import open_sequence
from bondlab.synth.campaign import render_campaign
from bondlab.synth.scene import WaveSpec
from bondlab.synth.sequence import choose_dropped_frames, render_sequence


def test_dropped_frames_are_logged(tmp_path, caplog):
    spec = WaveSpec(name="wave", shape=(24, 64), n_frames=20, drop_fraction=0.2, seed=3)
    render_sequence(spec, tmp_path)
    dropped = choose_dropped_frames(spec)
    assert len(dropped) == 4
    with caplog.at_level(logging.WARNING, logger="bondlab"):
        seq = open_sequence(tmp_path)
    assert seq.dropped_frames == [int(n) for n in dropped]
    [record] = [r for r in caplog.records if r.name == "bondlab.io.sequence"]
    assert record.levelno == logging.WARNING and str(seq.dropped_frames) in record.getMessage()


def test_clean_sequence_logs_nothing(tmp_path, caplog):
    render_sequence(WaveSpec(name="wave", shape=(24, 64), n_frames=8, seed=1), tmp_path)
    with caplog.at_level(logging.DEBUG, logger="bondlab"):
        open_sequence(tmp_path)
    assert [r for r in caplog.records if r.name.startswith("bondlab")] == []


def test_batch_logs_plan_and_failures(tmp_path, caplog):
    root = tmp_path / "c"
    render_campaign(root, samples=[(0.02, 0.04)], cycles=1, blade_times_s=(), n_frames=8,
                    corrupted=True)
    with caplog.at_level(logging.INFO, logger="bondlab.batch"):
        res = run_batch(root, tmp_path / "o", workers=1, progress=False)
    messages = [(r.levelno, r.getMessage()) for r in caplog.records if r.name == "bondlab.batch"]
    assert messages[0] == (logging.INFO, f"{root}: 2 experiment(s), 2 to run, "
                                         "0 unchanged since the last run")
    [failed] = res.failed
    assert (logging.WARNING, f"BROKEN/cycle1: failed: {failed['error']}") in messages
    assert any(m.startswith("W20-Ea40/cycle1: done in ") for _, m in messages)
