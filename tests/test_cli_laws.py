"""The `bondlab laws` command: JSON contract and one-line errors."""

import json

import pytest
from typer.testing import CliRunner

from bondlab.cli import app

runner = CliRunner()


def test_laws_json_thesis_beam():
    res = runner.invoke(app, ["laws", "model/scenes/thesis_beam.toml", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["v2D_m_s"] == pytest.approx(0.01385, rel=5e-3)
    for key in ("v1D_m_s", "v_inf_m_s", "d_m", "static_L_m", "El_bow_J_m2"):
        assert key in out


def test_laws_set_override_and_error():
    res = runner.invoke(app, ["laws", "thesis_beam", "--set", "blade.thickness=100e-6", "--json"])
    assert json.loads(res.stdout)["static_L_m"] == pytest.approx(49.98e-3, rel=5e-3)
    res = runner.invoke(app, ["laws", "thesis_beam", "--set", "adhesion.z0=-1"])
    assert res.exit_code == 2
    assert "adhesion.z0" in res.stderr and len(res.stderr.strip().splitlines()) == 1
