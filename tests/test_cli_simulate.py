"""The `bondlab simulate` command: models, JSON contract, --out, one-line errors."""

import json

import pytest
from typer.testing import CliRunner

from bondlab.cli import app

runner = CliRunner()


def _run(args):
    res = runner.invoke(app, ["simulate", *args])
    return res, (json.loads(res.stdout) if res.exit_code == 0 else None)


def test_simulate_1d_json_and_out(tmp_path):
    res, out = _run(["thesis_beam_1d", "--model", "1d", "--set", "run.t_end=1.0",
                     "--cells-per-zone", "1.5", "--no-error-estimate", "--json",
                     "--out", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    assert out["model"] == "1d" and out["status"] == "steady"
    assert 0.011 < out["velocity_m_s"] < 0.015 and out["wall_s"] > 0
    names = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert {"front.csv", "front.parquet", "profiles.parquet", "simulation.png"} <= set(names)


def test_simulate_auto_picks_the_law_and_says_why():
    res, out = _run(["thesis_beam", "--json"])
    assert res.exit_code == 0, res.output
    assert out["model"] == "law"
    assert out["velocity_m_s"] == pytest.approx(0.01385, rel=5e-3)
    assert out["notes"] and "law" in out["notes"][0]


def test_simulate_blade_and_wave():
    res, out = _run(["thesis_blade", "--model", "1d", "--set", "gravity.g=0", "--json"])
    assert res.exit_code == 0, res.output
    assert out["L_m"] == pytest.approx(49.98e-3, rel=2e-3)
    res, out = _run(["thesis_beam_1d", "--model", "wave", "--front-mm", "50",
                     "--no-error-estimate", "--json"])
    assert res.exit_code == 0, res.output
    assert out["velocity_m_s"] == pytest.approx(11.39e-3, rel=0.01)


def test_simulate_wave_2d_json_contract(tmp_path):
    res, out = _run(["thesis_beam", "--model", "wave", "--cells-per-zone", "1.5",
                     "--no-error-estimate", "--json", "--out", str(tmp_path / "w")])
    assert res.exit_code == 0, res.output
    for key in ("front_center_m", "front_edge_m", "velocity_edge_m_s"):
        assert key in out
    assert out["front_edge_m"] > out["front_center_m"]
    assert out["velocity_m_s"] == pytest.approx(14.2e-3, rel=0.01)  # BENCHMARKS.md
    assert {"front_shape.csv", "front_shape.parquet"} <= {p.name for p in
                                                          (tmp_path / "w").iterdir()}


@pytest.mark.parametrize(("args", "field"), [
    (["thesis_beam", "--model", "3d"], "--model"),
    (["thesis_beam_1d", "--model", "2d"], "plate.width"),
    (["thesis_beam", "--set", "adhesion.beta=0"], "adhesion.beta"),
    (["thesis_beam", "--window", "soon"], "--window"),
])
def test_simulate_bad_input_is_one_line(args, field):
    extra = ["--set", "run.t_end=0.2"] if "--window" in args else []
    res = runner.invoke(app, ["simulate", *args, *extra, "--model", "1d"] if "--window" in args
                        else ["simulate", *args])
    assert res.exit_code == 2, res.output
    assert field in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_simulate_convergence_study_json():
    res, out = _run(["thesis_beam_1d", "--set", "run.t_end=1.0", "--convergence",
                     "--levels", "3", "--cells-per-zone", "1.5", "--json"])
    assert res.exit_code == 0, res.output
    rows = out["convergence"]
    assert len(rows) == 3 and rows[0]["h_fine_m"] == pytest.approx(2 * rows[1]["h_fine_m"])
    assert rows[2]["observed_order"] == pytest.approx(2.0, abs=0.5)  # BDF2 + 3-point FV
    assert out["velocity_extrapolated_m_s"] == pytest.approx(rows[2]["velocity_m_s"],
                                                             rel=0.01)
