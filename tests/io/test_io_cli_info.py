"""``bondlab info SEQ --json``."""

import json
from pathlib import Path

import numpy as np
import tifffile
from typer.testing import CliRunner

from bondlab.cli import app

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"
runner = CliRunner()


def test_info_json_on_fixture():
    result = runner.invoke(app, ["info", str(FIXTURES / "wave_tif16"), "--json"])
    assert result.exit_code == 0, result.output
    info = json.loads(result.stdout)
    truth = json.loads((FIXTURES / "wave_tif16" / "truth.json").read_text())
    assert info["frames"] == len(truth["frame_numbers"])
    assert info["dropped_frames"] == truth["dropped_frames"]
    assert info["fps"] == pytest_approx(12.0, 0.01)
    assert info["shape"] == [64, 200] and info["dtype"] == "uint16"
    t = [f["t_recorded_s"] for f in truth["frames"]]
    assert abs(info["duration_s"] - (t[-1] - t[0])) < 2e-6


def pytest_approx(value, rel):
    import pytest

    return pytest.approx(value, rel=rel)


def test_info_stack_needs_fps(tmp_path):
    path = tmp_path / "stack.tif"
    tifffile.imwrite(path, np.zeros((5, 4, 6), np.uint16), photometric="minisblack")
    result = runner.invoke(app, ["info", str(path), "--json"])
    assert result.exit_code == 2
    assert "fps" in result.stderr and result.stdout == ""
    result = runner.invoke(app, ["info", str(path), "--fps", "10", "--json"])
    assert result.exit_code == 0
    info = json.loads(result.stdout)
    assert info["frames"] == 5 and abs(info["duration_s"] - 0.4) < 1e-12
    assert info["fps"] == pytest_approx(10.0, 1e-9)


def test_info_plain_and_errors(tmp_path):
    result = runner.invoke(app, ["info", str(FIXTURES / "wave_png8")])
    assert result.exit_code == 0 and "dtype: uint8" in result.stdout
    (tmp_path / "empty").mkdir()
    result = runner.invoke(app, ["info", str(tmp_path / "empty"), "--json"])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "frames: expected image files" in result.stderr
