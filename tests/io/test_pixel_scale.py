"""One pixel scale: :class:`Calibration` in every unit, the explicit ``px_per_mm`` and
``mm_per_px`` keywords, and the old names kept for one release (same result, a warning)."""

from __future__ import annotations

import logging
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.experiment import _calibration, read_experiment
from bondlab.io import open_sequence
from bondlab.io.calibration import Calibration, manual_calibration
from bondlab.io.frames import Sequence
from bondlab.synth import WaveSpec, render_disk
from bondlab.synth.blade import render_stopped_front

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"


def test_calibration_in_every_unit():
    cal = Calibration(20.0, 25.0, 0.02, 0.03)
    assert (cal.mm_per_px_x, cal.mm_per_px_y) == (0.05, 0.04)
    assert cal.m_per_px_x == pytest.approx(5e-5, rel=1e-15)
    assert cal.px_per_m_y == pytest.approx(25e3, rel=1e-15)
    record = cal.to_dict()
    assert record["px_per_mm_x"] == record["px_mm_x"] == 20.0
    assert record["mm_per_px_y"] == 0.04
    assert Calibration.from_dict(record) == cal
    old = {k: v for k, v in record.items() if not k.startswith(("px_per", "mm_per"))}
    assert Calibration.from_dict(old) == cal  # a record of the release before


def test_manual_calibration_from_either_unit():
    by_px = manual_calibration(12.5, 10.0)
    by_mm = manual_calibration(mm_per_px_x=0.08, mm_per_px_y=0.1)
    assert (by_mm.px_per_mm_x, by_mm.px_per_mm_y) == (12.5, 10.0)
    assert by_px == by_mm
    with pytest.raises(InputError, match="exactly one of px_per_mm_x and mm_per_px_x"):
        manual_calibration(12.5, mm_per_px_x=0.08)
    with pytest.raises(InputError, match="mm_per_px_x: expected a positive"):
        manual_calibration(mm_per_px_x=-0.08)


@pytest.mark.parametrize("call", [
    lambda: manual_calibration(px_mm_x=12.5),
    lambda: Calibration(px_mm_x=12.5, px_per_mm_y=12.5),
    lambda: render_disk((64, 64), 4.0, px_mm_x=12.5, noise_rel=0.0),
])
def test_old_keywords_warn(call):
    with pytest.warns(DeprecationWarning, match="px_mm_x=.*deprecated.*px_per_mm_x="):
        call()


def test_old_keywords_give_the_same_result():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        assert manual_calibration(px_mm_x=12.5) == manual_calibration(12.5)
        assert Calibration(px_mm_x=3.0, px_mm_y=4.0) == Calibration(3.0, 4.0)
        assert np.array_equal(render_disk((64, 64), 4.0, px_mm_x=12.5, px_mm_y=11.0, rng=1),
                              render_disk((64, 64), 4.0, 12.5, 11.0, rng=1))
    with pytest.warns(DeprecationWarning, match=r"WaveSpec\(px_mm_x=.*px_per_mm_x="):
        assert WaveSpec(px_mm_x=7.0) == WaveSpec(px_per_mm_x=7.0)
    assert WaveSpec(px_per_mm_x=7.0).px_mm_x == 7.0
    assert replace(WaveSpec(px_per_mm_x=7.0), x0_m=1e-3).px_per_mm_x == 7.0
    with pytest.warns(DeprecationWarning, match="mm_per_px="):
        old = render_stopped_front(0.03, rows=8, noise_rel=0.0, px_mm=0.1)
    new = render_stopped_front(0.03, rows=8, noise_rel=0.0, mm_per_px=0.1)
    assert np.array_equal(old.image, new.image) and new.m_per_px == old.px_m == 1e-4
    with pytest.raises(InputError, match="not both"):
        manual_calibration(12.5, px_mm_x=12.5)


def test_sequence_scale_keywords():
    folder = FIXTURES / "wave_tif16"
    by_px = open_sequence(folder, px_per_mm=(10.0, 12.5))
    by_mm = open_sequence(folder, mm_per_px=(0.1, 0.08))
    with pytest.warns(DeprecationWarning, match=r"open_sequence\(px_mm=.*px_per_mm="):
        by_old = open_sequence(folder, px_mm=(10.0, 12.5))
    for seq in (by_px, by_mm, by_old):
        assert (seq.px_per_mm_x, seq.px_per_mm_y) == (10.0, 12.5)
        assert (seq.px_mm_x, seq.px_mm_y) == (10.0, 12.5)
        info = seq.info()
        assert info["px_per_mm_x"] == info["px_mm_x"] == 10.0
    cal = manual_calibration(mm_per_px_x=0.1)
    assert open_sequence(folder, px_per_mm=cal).calibration is cal
    with pytest.raises(InputError, match="mm_per_px: expected positive finite mm per pixel"):
        open_sequence(folder, mm_per_px=0.0)
    with pytest.raises(InputError, match="not both"):
        open_sequence(folder, px_per_mm=10.0, mm_per_px=0.1)
    frames = [np.zeros((4, 6), np.uint16)] * 3
    seq = Sequence.from_frames(frames, [0.0, 0.1, 0.2], mm_per_px=0.25)
    assert seq.px_per_mm_x == seq.px_per_mm_y == 4.0


def _experiment(folder: Path, calibration: str) -> Path:
    folder.mkdir(parents=True)
    (folder / "experiment.toml").write_text(f'sample = "a"\n[calibration]\n{calibration}\n')
    return folder


def test_experiment_toml_mm_per_px_and_old_px_mm(tmp_path, caplog):
    new = read_experiment(_experiment(tmp_path / "new", "mm_per_px = 0.2"))
    with caplog.at_level(logging.WARNING, logger="bondlab.experiment"):
        old = read_experiment(_experiment(tmp_path / "old", "px_mm = 0.2"))
    [record] = caplog.records
    assert "calibration.px_mm is deprecated" in record.getMessage()
    assert new.mm_per_px == old.mm_per_px == old.px_mm == 0.2
    cal = _calibration(new)
    assert cal.px_per_mm_x == pytest.approx(5.0, rel=1e-15)
    assert cal.mm_per_px_x == pytest.approx(0.2, rel=1e-15)
    with pytest.raises(InputError, match="calibration.mm_per_px: expected mm_per_px or its"):
        read_experiment(_experiment(tmp_path / "both", "mm_per_px = 0.2\npx_mm = 0.2"))
