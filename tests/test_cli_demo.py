"""`bondlab demo`, `bondlab batch` and `bondlab compare`: the whole pipeline from the CLI."""

import json
import time

import pytest
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.synth.campaign import render_campaign

runner = CliRunner()


def _refuse(token):
    raise AssertionError(f"non-standard JSON token {token}")


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "bondlab-demo"
    t0 = time.perf_counter()
    res = runner.invoke(app, ["demo", str(out)])
    wall = time.perf_counter() - t0
    assert res.exit_code == 0, res.output
    return out, res.stdout, wall


def test_demo_writes_the_report_and_summary(demo_dir):
    out, stdout, wall = demo_dir
    assert wall < 120.0
    assert (out / "report.html").is_file()
    assert f"report: {out / 'report.html'}" in stdout
    for sample in ("W10-Ea40", "W20-Ea40", "W40-Ea40", "W20-Ea25", "W20-Ea60", "BLADE-1"):
        assert sample in stdout
    assert "failed (deliberately corrupted): BROKEN/cycle1" in stdout
    assert "Ea offset:" in stdout
    for name in ("results.parquet", "samples.csv", "budgets.parquet", "batch.json"):
        assert (out / "batch" / name).is_file()


def test_demo_again_resumes_and_json(demo_dir):
    out, _, _ = demo_dir
    res = runner.invoke(app, ["demo", str(out), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout, parse_constant=_refuse)  # strict JSON (issue 15)
    assert data["skipped"] == data["experiments"] == 19
    assert abs(data["offset_J_m2"] - data["offset_true_J_m2"]) < 3 * data["offset_u_J_m2"]
    assert data["report"].endswith("report.html")


def test_compare_cli_json_and_model_override(demo_dir):
    out, _, _ = demo_dir
    res = runner.invoke(app, ["compare", str(out / "EXPERIMENTS.toml"), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert {e["model"] for e in data["experiments"]} == {"law"}
    assert "adhesion.Ea_offset" in data["fit"]["values"]
    res = runner.invoke(app, ["compare", str(out / "missing.toml")])
    assert res.exit_code == 2 and "missing.toml" in res.stderr
    res = runner.invoke(app, ["compare", str(out / "EXPERIMENTS.toml"), "--model", "fem"])
    assert res.exit_code == 2 and "--model" in res.stderr
    res = runner.invoke(app, ["compare", str(out / "EXPERIMENTS.toml"), "--model", "law"])
    assert res.exit_code == 0 and "model law forced (--model)" in res.stdout


def test_batch_cli_json_quiet(tmp_path):
    root = tmp_path / "c"
    render_campaign(root, samples=[(0.02, 0.04)], cycles=1, blade_times_s=(), n_frames=8,
                    corrupted=True, seed=3)
    res = runner.invoke(app, ["batch", str(root), "--out", str(tmp_path / "o"),
                              "--workers", "1", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)  # nothing else on stdout
    assert data["experiments"] == 2 and len(data["failed"]) == 1
    assert data["samples"][0]["sample"] == "W20-Ea40"
    res = runner.invoke(app, ["batch", str(root), "--out", str(root)])
    assert res.exit_code == 2 and "--out" in res.stderr
