"""``bondlab track SEQ`` (JSON summary, --out tables and figures, calibration, errors)."""

import json

import pandas as pd
import pytest
import tifffile
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.synth import WaveSpec, render_disk, render_sequence

runner = CliRunner()


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli") / "seq"
    spec = WaveSpec(shape=(96, 300), n_frames=20, supersample=1, velocity_m_s=0.015,
                    drop_fraction=0.1, noise_rel=0.02)
    truth = render_sequence(spec, folder)
    return spec, folder, truth


def test_json_summary(recording):
    spec, folder, truth = recording
    result = runner.invoke(app, ["track", str(folder), "--mm-per-px", "0.1", "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["status"] == "steady"
    assert out["velocity_m_s"] == pytest.approx(spec.velocity_m_s, rel=0.01)
    assert 0 < out["velocity_u_m_s"] < 0.01 * spec.velocity_m_s
    assert out["dropped_frames"] == truth["dropped_frames"]
    assert out["frames_used"] == len(truth["frame_numbers"])
    assert len(out["lines"]) == 3
    for line, y_m in zip(out["lines"], truth["lines_m"], strict=True):
        assert line["y_m"] == pytest.approx(y_m)
        assert line["velocity_m_s"] == pytest.approx(spec.velocity_m_s, rel=0.01)
        assert line["velocity_u_m_s"] > 0 and line["t_start_s"] < line["t_end_s"]
    assert out["metadata"]["calibration"]["px_mm_x"] == pytest.approx(10.0)
    assert "files" not in out


def test_out_writes_tables_and_figures(recording, tmp_path):
    _, folder, truth = recording
    out_dir = tmp_path / "out"
    result = runner.invoke(app, ["track", str(folder), "--mm-per-px", "0.1", "--lines", "2",
                                 "--out", str(out_dir), "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert len(out["lines"]) == 2
    for name in ("fronts.csv", "fronts.parquet", "contours.csv", "chronograph.png",
                 "velocity.png"):
        assert (out_dir / name).is_file(), name
    fronts = pd.read_parquet(out_dir / "fronts.parquet")
    assert list(fronts.columns) == ["frame", "t_s", "line", "y_m", "x_m", "quality"]
    assert len(fronts) == 2 * len(truth["frame_numbers"])
    assert pd.read_csv(out_dir / "fronts.csv").shape == fronts.shape
    assert sorted(out["files"]) == sorted(str(p) for p in out_dir.iterdir())


def test_human_readable_output(recording):
    _, folder, _ = recording
    result = runner.invoke(app, ["track", str(folder), "--mm-per-px", "0.1"])
    assert result.exit_code == 0, result.output
    assert "status: steady" in result.stdout and "velocity_m_s:" in result.stdout


def test_calibration_disk(recording, tmp_path):
    spec, folder, _ = recording
    disk = tmp_path / "disk.tif"
    tifffile.imwrite(disk, render_disk((160, 160), 10.0, 10.0, rng=0))
    result = runner.invoke(app, ["track", str(folder), "--calib", str(disk),
                                 "--diameter-mm", "10", "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["metadata"]["calibration"]["method"] == "disk-ellipse"
    assert out["velocity_m_s"] == pytest.approx(spec.velocity_m_s, rel=0.01)


def test_direction_fps_and_window_options(recording, tmp_path):
    _, folder, _ = recording
    result = runner.invoke(app, ["track", str(folder), "--mm-per-px", "0.1", "--direction",
                                 "+x", "--fps", "12", "--window", "0.2,1.2", "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert all(0.2 <= ln["t_start_s"] and ln["t_end_s"] <= 1.2 for ln in out["lines"])


@pytest.mark.parametrize("args, message", [
    ([], "--mm-per-px"),                                         # no scale
    (["--mm-per-px", "0.1", "--calib", "x.tif"], "exactly one"),
    (["--calib", "x.tif"], "diameter"),
    (["--mm-per-px", "-1"], "mm_per_px"),
    (["--mm-per-px", "0.1", "--direction", "up"], "direction"),
    (["--mm-per-px", "0.1", "--roi", "1,2,3"], "roi"),
    (["--mm-per-px", "0.1", "--method", "canny"], "method"),
    (["--mm-per-px", "0.1", "--window", "soon"], "window"),
])
def test_bad_input_is_one_line_exit_2(recording, args, message):
    _, folder, _ = recording
    result = runner.invoke(app, ["track", str(folder), *args, "--json"])
    assert result.exit_code == 2, result.output
    assert message in result.stderr and result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1


def test_out_refuses_the_input_folder(recording):
    _, folder, _ = recording
    result = runner.invoke(app, ["track", str(folder), "--mm-per-px", "0.1", "--out",
                                 str(folder), "--json"])
    assert result.exit_code == 2
