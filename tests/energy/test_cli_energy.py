"""The ``bondlab energy`` command."""

import json

import pytest
from typer.testing import CliRunner

from bondlab.cli import app

runner = CliRunner()


def _run(*args):
    return runner.invoke(app, ["energy", *args])


def test_energy_json_thesis_budget():
    res = _run("--tb", "310e-6", "--lc", "0.06", "--a", "1.5e-3", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["L_m"] == pytest.approx(62.5e-3)
    assert out["energy_u_rel"] == pytest.approx(0.107748, abs=1e-6)
    assert out["energy_u_J_m2"] == pytest.approx(out["energy_u_rel"] * out["energy_J_m2"])
    assert [row["input"] for row in out["budget"]] == ["Ee", "tw", "tb", "Lc", "a", "b"]
    assert set(out["budget"][0]) == {"input", "value", "u", "sensitivity", "contribution_rel"}


@pytest.mark.parametrize("method", ["rss", "mc"])
def test_energy_methods_and_materials(method):
    res = _run("--tb", "310e-6", "--length", "0.0625", "--material", "si100-110", "--budget",
               method, "--draws", "100000", "--correction", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["material"] == "si100-110" and out["correction"] is True
    assert 0.04 < out["energy_u_rel"] < 0.07


def test_energy_custom_material_and_self_consistent_a():
    res = _run("--tb", "310e-6", "--lc", "0.06", "--material", "custom", "--modulus", "160e9",
               "--nu", "0.29", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["L_m"] == pytest.approx(out["Lc_m"] + out["a_m"] + out["b_m"], rel=1e-14)
    assert out["a_m"] == pytest.approx(1.527e-3, abs=1e-6)


@pytest.mark.parametrize(
    "args",
    [
        ["--tb", "310e-6"],
        ["--tb", "310e-6", "--length", "0.06", "--lc", "0.05"],
        ["--tb", "310e-6", "--length", "0"],
        ["--tb", "310e-6", "--length", "-0.06"],
        ["--tb", "0.07", "--length", "0.06"],
        ["--tb", "310e-6", "--lc", "0.06", "--wavelength", "0"],
        ["--tb", "310e-6", "--length", "0.06", "--wavelength", "-1e-6"],
        ["--tb", "310e-6", "--length", "0.06", "--material", "steel"],
        ["--tb", "310e-6", "--length", "0.06", "--budget", "gum"],
        ["--tb", "310e-6", "--length", "0.06", "--material", "custom"],
    ],
)
def test_energy_bad_input_is_one_line_exit_2(args):
    res = _run(*args, "--json")
    assert res.exit_code == 2
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
